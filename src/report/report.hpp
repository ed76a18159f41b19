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
  model::Scheme scheme = model::Scheme::Logo;
  std::string database, filter;    // where the data came from
  std::string generated_at, tool_version;
  const model::Dataset* data = nullptr;
  std::vector<model::Validation> validations;     // applicable models, in registry order
  std::vector<std::string> not_applicable;        // models whose form cannot answer this scheme
  std::vector<model::AblationRow> ablation;

  // The lowest median relative error among non-baseline models that predict at least 90 % of rows.
  const model::Validation* best() const;
  const model::Validation* find(const std::string& model) const;
};

Report build(const model::Dataset& data, model::Scheme scheme, const std::vector<std::string>& models,
             bool with_ablation);

nlohmann::json to_json(const Report& report);
std::string to_markdown(const Report& report);
std::string to_html(const Report& report);

// Titles and the short guide shared by the formats.
std::string title(model::Scheme scheme);
std::string how_to_read(model::Scheme scheme);
std::string percent(double fraction, int decimals = 1);  // "12.3 %", "-" for NaN
std::string fixed(double value, int decimals);            // "-" for NaN

}  // namespace volperf::report
