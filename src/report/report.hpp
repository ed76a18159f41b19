#pragma once
// Cross-validation reports (leave one GPU out, leave one workload out) in Markdown, JSON and HTML.
// build() runs the models; the writers only format, so a new output or plot never re-runs a model.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/dataset.hpp"
#include "model/validate.hpp"

namespace volperf::report {

struct Report {
  model::Scheme scheme = model::Scheme::UnseenGpu;
  std::string from_type, to_type;  // Transfer: the device types trained from and predicted
  std::string database, filter;    // where the data came from
  // Cross-suite transfer (build_cross_suite): fitted on train_source (and test_source's from_type timings),
  // predicting test_source's to_type timings; empty for a cross-validation within the data.
  std::string train_source, test_source;
  bool by_architecture = false;  // UnseenGpu: leave one architecture out (FitContext::by_architecture)
  std::string generated_at, tool_version;
  const model::Dataset* data = nullptr;
  std::vector<model::Validation> validations;     // applicable models, in registry order
  std::vector<std::string> not_applicable;        // models whose form cannot answer this scheme
  std::vector<model::AblationRow> ablation;

  // The lowest median relative error among non-baseline models that predict at least 90 % of rows.
  const model::Validation* best() const;
  const model::Validation* find(const std::string& model) const;
};

// `context` names the scheme (and for Transfer the device types); Transfer has no ablation.
Report build(const model::Dataset& data, const model::FitContext& context, const std::vector<std::string>& models,
             bool with_ablation);

// Transfer across suites: each model fitted once as model::cross_suite fits it; one "fold" per model.
Report build_cross_suite(const model::Dataset& data, const model::FitContext& context, const std::vector<std::string>& models,
                         const std::string& train_source, const std::string& test_source);

nlohmann::json to_json(const Report& report);
std::string to_markdown(const Report& report);
std::string to_html(const Report& report);

// Titles and the short guide shared by the formats.
std::string title(const Report& report);
std::string how_to_read(const Report& report);
std::string percent(double fraction, int decimals = 1);  // "12.3 %", "-" for NaN
std::string fixed(double value, int decimals);            // "-" for NaN

}  // namespace volperf::report
