#pragma once
// The collection report (volperf report summary): what was measured, where and when, and how well every
// planner model predicts it, with the thesis's figures 4.8 (average times per volume and GPU), 4.9
// (measured vs. predicted per GPU for each volume) and 4.11 (relative error per GPU), per-GPU error
// bars of every model and the speed-vs-error table. build() runs the models; the writers only format.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/dataset.hpp"
#include "model/validate.hpp"
#include "plan/split_check.hpp"
#include "store/database.hpp"

namespace volperf::report {

struct Provenance {
  struct Run {
    std::string uuid, kind, device, host, started_at, finished_at, status, tool_version, git_revision, image;
    long long results = 0;  // configuration results stored
  };
  struct Device {
    std::string name, type, vendor, fingerprint;
    double measured_bandwidth_gbs = model::missing, measured_fp32_gflops = model::missing;
  };
  struct Source {
    std::string name, description, imported_at;
    long long devices = 0, timings = 0;
  };
  std::vector<Run> runs;
  std::vector<Device> devices;
  std::vector<Source> sources;
  std::string first, last;  // earliest start and latest finish of the collect runs
};

Provenance load_provenance(const store::Database& db);

struct Summary {
  std::string database, generated_at, tool_version, filter;
  double image_pixels = model::default_collect_pixels;  // collected times are shown at this image size
  model::Dataset data;
  Provenance provenance;
  std::vector<model::Validation> logo, lovo;  // every applicable model
  std::string logo_note, lovo_note;           // why a scheme could not run, when it could not
  std::vector<std::string> unmatched;         // GPUs without vendor figures (no catalog match)
  std::vector<plan::SplitCheck> splits;       // split frames (collect --split), measured vs predicted
  std::string split_note;

  // The lowest median error among non-baseline models that predict at least 90 % of the rows.
  const model::Validation* best(model::Scheme scheme) const;
  const model::Validation* find(model::Scheme scheme, const std::string& model) const;
  // Volumes in the thesis's order: by resolution (voxels), then name.
  std::vector<int> volumes_by_resolution() const;
  std::string device_label(int device) const;  // "name (CPU)" for non-GPU devices
};

struct SummaryOptions {
  std::vector<std::string> models;           // registry names
  std::optional<std::string> device_type;    // only these devices
};

// Throws Error(Input) when the database holds no collected ray-caster timings.
Summary build_summary(const store::Database& db, const SummaryOptions& options);

std::string summary_html(const Summary& summary);
std::string summary_markdown(const Summary& summary);
nlohmann::json summary_json(const Summary& summary);

}  // namespace volperf::report
