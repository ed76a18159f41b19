// volperf report logo|lovo: cross-validated accuracy of the planner's models, as Markdown, JSON or HTML;
// volperf report summary: the collection report (thesis figures 4.8, 4.9, 4.11, model errors, provenance).
#include <filesystem>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/output.hpp"
#include "model/model.hpp"
#include "report/extrapolation.hpp"
#include "report/report.hpp"
#include "report/summary.hpp"
#include "store/database.hpp"

namespace volperf::cli {
namespace {

struct ReportOptions {
  std::string model = "all", format = "md", out = "reports", source, device_type;
  std::string from = "cpu", to = "gpu";  // report transfer
  std::string train_source, test_source;  // report transfer across suites
  std::string by = "gpu";                 // report logo: hold out one GPU or one architecture
  bool no_ablation = false;
};

std::vector<std::string> chosen_models(const std::string& option) {
  if (option == "all") return model::model_names();
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= option.size()) {
    const std::size_t comma = std::min(option.find(',', start), option.size());
    const std::string name = option.substr(start, comma - start);
    try {
      model::make_model(name);
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--model: ") + e.what());
    }
    out.push_back(name);
    start = comma + 1;
  }
  return out;
}

void run_report(const Globals& g, const ReportOptions& o, model::Scheme scheme) {
  const auto models = chosen_models(o.model);
  if (scheme == model::Scheme::Transfer && o.from == o.to)
    fail_usage("--from and --to name the same device type '" + o.from + "'");
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  model::DatasetFilter filter;
  if (!o.source.empty()) filter.source = o.source;
  if (!o.device_type.empty()) filter.device_type = o.device_type;
  const auto data = model::load_dataset(db, filter);
  if (data.rows.empty())
    throw Error(ErrorKind::Input, g.db_path + ": no timings to report on" +
                                      (o.source.empty() ? "" : " from source '" + o.source + "'") +
                                      " (collect some, or 'volperf import' published ones)");
  model::FitContext context{scheme};
  context.by_architecture = scheme == model::Scheme::UnseenGpu && o.by == "architecture";
  if (context.by_architecture) {
    bool any = false;
    for (const auto& d : data.devices) any = any || !d.architecture.empty();
    if (!any) throw Error(ErrorKind::Input, g.db_path + ": no device has an architecture to leave out (import devices with one)");
  }
  if (scheme == model::Scheme::Transfer) {
    context.from_type = o.from, context.to_type = o.to;
    for (const auto* type : {&o.from, &o.to}) {
      bool any = false;
      for (const auto& d : data.devices) any = any || d.device_type == *type;
      if (!any)
        throw Error(ErrorKind::Input, g.db_path + ": no timings of " + *type + " devices to transfer " +
                                          (type == &o.from ? "from" : "to"));
    }
  }
  const bool cross = !o.train_source.empty() || !o.test_source.empty();
  if (cross && (o.train_source.empty() || o.test_source.empty()))
    fail_usage("--train-source and --test-source go together");
  if (cross && o.train_source == o.test_source) fail_usage("--train-source and --test-source name the same source");
  if (cross && !o.source.empty()) fail_usage("--source and --train-source/--test-source exclude each other");
  if (cross)
    for (const auto* source : {&o.train_source, &o.test_source}) {
      bool any = false;
      for (const auto& w : data.workloads) any = any || w.source == *source;
      if (!any) throw Error(ErrorKind::Input, g.db_path + ": no timings from source '" + *source + "' (volperf import them)");
    }
  auto r = cross ? report::build_cross_suite(data, context, models, o.train_source, o.test_source)
                 : report::build(data, context, models, !o.no_ablation);
  r.database = g.db_path;
  if (!o.source.empty()) r.filter = "source " + o.source;
  if (!o.device_type.empty()) r.filter += (r.filter.empty() ? "" : ", ") + std::string("device type ") + o.device_type;

  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  const std::string ext = o.format == "json" ? "json" : o.format == "html" ? "html" : "md";
  const std::string stem = cross ? "transfer-" + o.train_source + "-to-" + o.test_source
                           : context.by_architecture ? std::string("loao")
                                                     : model::to_string(scheme);
  const std::string path = (std::filesystem::path(o.out) / (stem + "." + ext)).string();
  output::write_file(path, o.format == "json"   ? report::to_json(r).dump(2) + "\n"
                           : o.format == "html" ? report::to_html(r)
                                                : report::to_markdown(r));

  const auto* best = r.best();
  if (g.json) {
    nlohmann::json summary = report::to_json(r)["summary"];
    print_json({{"path", path}, {"best_model", best ? nlohmann::json(best->summary.model) : nlohmann::json(nullptr)},
                {"summary", summary}});
    return;
  }
  Table t({"model", "median rel. err", "mean rel. err", "R^2", "coverage 80", "predicted", "fit+CV ms"});
  for (const auto& v : r.validations)
    t.add({v.summary.model, report::percent(v.summary.median_rel_error), report::percent(v.summary.mean_rel_error),
           report::fixed(v.summary.r2, 3), report::fixed(v.summary.coverage_80, 2),
           std::to_string(v.summary.predicted) + "/" + std::to_string(v.summary.rows), report::fixed(v.summary.fit_ms, 0)});
  t.print();
  if (!r.not_applicable.empty()) {
    std::string names;
    for (const auto& n : r.not_applicable) names += (names.empty() ? "" : ", ") + n;
    log::info("not applicable to " + model::to_string(scheme) + ": " + names);
  }
  std::printf("wrote %s\n", path.c_str());
}

std::string write_report(const std::string& dir, const std::string& stem, const std::string& format,
                         const std::string& text) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::string ext = format == "json" ? "json" : format == "html" ? "html" : "md";
  const std::string path = (std::filesystem::path(dir) / (stem + "." + ext)).string();
  output::write_file(path, text);
  return path;
}

void run_summary(const Globals& g, const ReportOptions& o) {
  report::SummaryOptions options;
  options.models = chosen_models(o.model);
  if (!o.device_type.empty()) options.device_type = o.device_type;
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  const auto summary = report::build_summary(db, options);
  const std::string text = o.format == "json" ? report::summary_json(summary).dump(2) + "\n"
                           : o.format == "html" ? report::summary_html(summary)
                                                : report::summary_markdown(summary);
  const std::string path = write_report(o.out, "summary", o.format, text);
  const auto* logo = summary.best(model::Scheme::UnseenGpu);
  const auto* lovo = summary.best(model::Scheme::UnseenVolume);
  if (g.json) {
    print_json({{"path", path},
                {"devices", summary.data.devices.size()},
                {"volumes", summary.data.workloads.size()},
                {"best_logo", logo ? nlohmann::json(logo->summary.model) : nlohmann::json(nullptr)},
                {"best_lovo", lovo ? nlohmann::json(lovo->summary.model) : nlohmann::json(nullptr)}});
    return;
  }
  for (const auto* note : {&summary.logo_note, &summary.lovo_note})
    if (!note->empty()) log::info(*note);
  std::printf("%zu device(s), %zu volume(s); best unseen-GPU model: %s; best unseen-volume model: %s\nwrote %s\n",
              summary.data.devices.size(), summary.data.workloads.size(), logo ? logo->summary.model.c_str() : "-",
              lovo ? lovo->summary.model.c_str() : "-", path.c_str());
}

void add_summary(CLI::App* parent, Globals& g) {
  auto o = std::make_shared<ReportOptions>();
  o->format = "html";
  CLI::App* cmd = parent->add_subcommand(
      "summary", "The collection report: measured vs. predicted per volume and GPU (thesis Fig. 4.8, 4.9, 4.11), "
                 "errors per GPU and model, speed vs. error, provenance");
  cmd->add_option("--model", o->model, "a model name, a comma-separated list, or all")->capture_default_str();
  cmd->add_option("--format", o->format, "html, md or json")->check(CLI::IsMember({"md", "json", "html"}))->capture_default_str();
  cmd->add_option("--out-dir,--out", o->out, "directory the report is written to (--out: the old name)")->capture_default_str();
  cmd->add_option("--device-type", o->device_type, "only devices of this type (gpu, cpu, accelerator, other)");
  cmd->callback([&g, o] { run_summary(g, *o); });
}

struct ExtrapolationOptions {
  std::string model = "work-rates", format = "md", out = "reports";
  double train_max_bytes = 256.0 * 256 * 256;
};

void run_extrapolation(const Globals& g, const ExtrapolationOptions& o) {
  try {
    model::make_model(o.model);
  } catch (const std::invalid_argument& e) {
    fail_usage(std::string("--model: ") + e.what());
  }
  if (!(o.train_max_bytes > 0)) fail_usage("--train-max-bytes must be a positive number of bytes");
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  const auto data = model::load_dataset(db, {.source = "collected", .device_type = std::nullopt,
                                             .image_pixels = model::common_collect_pixels(db)});
  if (data.rows.empty()) throw Error(ErrorKind::Input, g.db_path + ": no ray-caster timings to report on (collect some)");
  auto r = report::build_extrapolation(data, o.model, o.train_max_bytes);
  r.database = g.db_path;
  const std::string path = write_report(o.out, "extrapolation", o.format,
                                        o.format == "json" ? report::to_json(r).dump(2) + "\n" : report::to_markdown(r));
  if (g.json) {
    print_json({{"path", path}, {"report", report::to_json(r)}});
    return;
  }
  Table t({"size ratio", "errors", "median rel. err", "bias", "coverage 80"});
  for (const auto& b : r.bins)
    t.add({"x" + report::fixed(b.low, 0) + " to " + (std::isfinite(b.high) ? "x" + report::fixed(b.high, 0) : "-"),
           std::to_string(b.errors), report::percent(b.median_rel_error), report::fixed(b.median_log_error, 3),
           report::fixed(b.coverage_80, 2)});
  t.print();
  std::printf("leave the largest out (fitted up to %s bytes): %zu timings, median %s, coverage %s\nwrote %s\n",
              report::fixed(o.train_max_bytes, 0).c_str(), r.largest_summary.errors,
              report::percent(r.largest_summary.median_rel_error).c_str(), report::fixed(r.largest_summary.coverage_80, 2).c_str(),
              path.c_str());
}

void add_extrapolation(CLI::App* parent, Globals& g) {
  auto o = std::make_shared<ExtrapolationOptions>();
  CLI::App* cmd = parent->add_subcommand(
      "extrapolation", "Larger volumes from smaller ones: every collected volume predicted by the volume step's model "
                       "fitted on smaller ones only, by size ratio, and the leave-the-largest-out split");
  cmd->add_option("--model", o->model, "an unseen-volume model (work-rates needs counted work)")->capture_default_str();
  cmd->add_option("--train-max-bytes", o->train_max_bytes,
                  "leave the largest out: fit on the volumes of at most this many bytes (default 256^3)")
      ->capture_default_str();
  cmd->add_option("--format", o->format, "md or json")->check(CLI::IsMember({"md", "json"}))->capture_default_str();
  cmd->add_option("--out-dir,--out", o->out, "directory the report is written to")->capture_default_str();
  cmd->callback([&g, o] { run_extrapolation(g, *o); });
}

void add_scheme(CLI::App* parent, Globals& g, const char* name, const char* help, model::Scheme scheme) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = parent->add_subcommand(name, help);
  if (scheme == model::Scheme::Transfer) {
    cmd->add_option("--from", o->from, "device type trained from (gpu, cpu, accelerator, other)")->capture_default_str();
    cmd->add_option("--to", o->to, "device type predicted")->capture_default_str();
    cmd->add_option("--train-source", o->train_source,
                    "across suites: learn on this imported source (and the test source's --from timings only) ...");
    cmd->add_option("--test-source", o->test_source, "... and predict this source's --to timings, never seen");
  }
  if (scheme == model::Scheme::UnseenGpu)
    cmd->add_option("--by", o->by, "hold out one gpu at a time, or every GPU of one architecture (writes loao.*)")
        ->check(CLI::IsMember({"gpu", "architecture"}))
        ->capture_default_str();
  cmd->add_option("--model", o->model, "a model name, a comma-separated list, or all")->capture_default_str();
  cmd->add_option("--format", o->format, "md, json or html")->check(CLI::IsMember({"md", "json", "html"}))->capture_default_str();
  cmd->add_option("--out-dir,--out", o->out, "directory the report is written to (--out: the old name)")->capture_default_str();
  cmd->add_option("--source", o->source, "only this data source: 'collected' or an imported source name");
  cmd->add_option("--device-type", o->device_type, "only devices of this type (gpu, cpu, accelerator, other)");
  cmd->add_flag("--no-ablation", o->no_ablation, "skip the feature ablation table");
  cmd->callback([&g, o, scheme] { run_report(g, *o, scheme); });
}

void setup_report(CLI::App& parent, Globals& g) {
  CLI::App* report = parent.add_subcommand("report", "Reports: the collection (summary) and the models' cross-validated accuracy (logo, lovo)");
  report->require_subcommand(1, 1);
  add_scheme(report, g, "logo", "Leave one GPU out: how well each model predicts an unseen GPU", model::Scheme::UnseenGpu);
  add_scheme(report, g, "lovo", "Leave one workload out: how well each model predicts an unseen volume or size",
             model::Scheme::UnseenVolume);
  add_scheme(report, g, "transfer",
             "Devices of one type predicted from another (--from cpu --to gpu): each fold holds out one workload's "
             "timings on the target type, as a workload measured on the source type only",
             model::Scheme::Transfer);
  add_summary(report, g);
  add_extrapolation(report, g);
}

VOLPERF_COMMAND("report", setup_report);

}  // namespace
}  // namespace volperf::cli
