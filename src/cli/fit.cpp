// volperf fit: ordinary least squares on the columns of a CSV file, with the diagnostics of model/ols.
#include <cmath>
#include <cstdio>

#include "cli/command.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "model/ols.hpp"

namespace volperf::cli {
namespace {

struct FitOptions {
  std::string csv, target;
  std::vector<std::string> features;
  bool no_intercept = false;
};

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string g10(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : "inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

void run_fit(const Globals& g, FitOptions o) {
  for (auto& f : o.features) f = util::trim(f);  // "--features a, b" means a and b
  for (const auto& f : o.features)
    if (f == o.target) fail_usage("--target '" + o.target + "' is also listed in --features");
  const auto table = csv::Table::read(o.csv);
  const std::size_t target = table.require(o.target);
  std::vector<std::size_t> columns;
  for (const auto& f : o.features) columns.push_back(table.require(f));

  const Eigen::Index n = Eigen::Index(table.size()), k = Eigen::Index(columns.size());
  const Eigen::Index coefficients = k + (o.no_intercept ? 0 : 1);
  if (n < coefficients)
    fail_input(o.csv, std::to_string(n) + " data rows for " + std::to_string(coefficients) +
                          " coefficients: at least as many rows as coefficients are needed");
  Eigen::MatrixXd x(n, k);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& row = table.rows()[std::size_t(i)];
    y[i] = table.number(row, target);
    for (Eigen::Index j = 0; j < k; ++j) x(i, j) = table.number(row, columns[std::size_t(j)]);
  }
  model::OlsOptions options;
  options.intercept = !o.no_intercept;
  const auto fit = model::fit_ols(x, y, o.features, options);

  if (g.json) {
    nlohmann::json coef = nlohmann::json::array(), se = nlohmann::json::array();
    for (Eigen::Index j = 0; j < fit.coefficients.size(); ++j) {
      coef.push_back(fit.aliased[std::size_t(j)] ? nlohmann::json(nullptr) : number_or_null(fit.coefficients[j]));
      se.push_back(number_or_null(fit.std_errors[j]));
    }
    print_json({{"file", o.csv},
                {"target", o.target},
                {"names", fit.names},
                {"coefficients", coef},
                {"std_errors", se},
                {"residual_sd", number_or_null(fit.residual_sd)},
                {"r_squared", number_or_null(fit.r_squared)},
                {"rank", fit.rank},
                {"condition_number", number_or_null(fit.condition_number)},
                {"rows", fit.rows},
                {"df_residual", fit.df_residual},
                {"warnings", fit.warnings}});
  } else {
    Table t({"term", "estimate", "std. error"});
    for (Eigen::Index j = 0; j < fit.coefficients.size(); ++j)
      t.add({fit.names[std::size_t(j)], fit.aliased[std::size_t(j)] ? "aliased" : g10(fit.coefficients[j]),
             g10(fit.std_errors[j])});
    t.print();
    std::printf("\nrows %lld, rank %lld, residual SD %s (%lld df), R^2 %s, condition number %s (scaled design)\n",
                (long long)fit.rows, (long long)fit.rank, g10(fit.residual_sd).c_str(), (long long)fit.df_residual,
                g10(fit.r_squared).c_str(), g10(fit.condition_number).c_str());
  }
  for (const auto& w : fit.warnings) log::warn(o.csv + ": " + w);
}

void setup_fit(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<FitOptions>();
  CLI::App* cmd = parent.add_subcommand("fit", "Ordinary least squares on CSV columns, with rank and conditioning");
  cmd->add_option("--csv", o->csv, "input table (header row, comma-separated, RFC 4180)")->required();
  cmd->add_option("--target", o->target, "column to explain")->required();
  cmd->add_option("--features", o->features, "comma-separated regressor columns, in coefficient order")
      ->required()
      ->delimiter(',');
  cmd->add_flag("--no-intercept", o->no_intercept, "fit through the origin (R^2 is then taken about zero, not the mean: "
                "1 - RSS / sum(y^2), near 1 for most data and not comparable with a fit with intercept)");
  cmd->callback([&g, o] { run_fit(g, *o); });
}

VOLPERF_COMMAND("fit", setup_fit);

}  // namespace
}  // namespace volperf::cli
