// volperf frame --volume FILE: dynamic frame prediction (thesis §3.2, §4.1) on the current device. Measures
// a random training sequence and an independent test sequence, fits volperf's model and the thesis's,
// reports accuracy, cost and the ablation, and stores every frame with its features in the database.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "cli/command.hpp"
#include "collect/records.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "device/discovery.hpp"
#include "device/session.hpp"
#include "frame/frame_store.hpp"
#include "frame/recompute.hpp"
#include "frame/report.hpp"
#include "render/device_fit.hpp"
#include "store/records.hpp"
#include "store/runs.hpp"
#include "store/volumes.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

namespace volperf::cli {
namespace {

struct FrameOptions {
  std::string volume, sequence = "random", image = "512x512", device, csv, terms, form = "auto", statistic = "median";
  std::string refit;      // a stored frame run to refit instead of measuring
  std::string recompute;  // with refit: the run's volume, to recompute the stored frames' features
  int train = frame::StudyOptions{}.train_frames, test = -1, repeats = 5, warmup = 1, probe = frame::default_probe_resolution, window = 3;
  double small_change = 0.1;
  std::uint64_t seed = 1;
  bool count = false;
  bool probe_given = false;
  bool train_given = false;  // with refit: fit on the first `train` stored training frames
};

frame::StudyOptions study_options(const FrameOptions& o) {
  frame::StudyOptions s;
  try {
    s.test_kind = frame::parse_sequence_kind(o.sequence);
  } catch (const std::invalid_argument& e) {
    fail_usage(std::string("--sequence: ") + e.what());
  }
  const auto [w, h] = parse_image_size(o.image, 8, 8192);  // the feature pre-pass needs a few pixels per ray
  if (o.train < 10) fail_usage("--train: at least 10 training frames are needed, got " + std::to_string(o.train));
  const int test = o.test < 0 ? (s.test_kind == frame::SequenceKind::Realistic ? 144 : 70) : o.test;
  if (test < 2) fail_usage("--test: at least 2 test frames are needed, got " + std::to_string(test));
  if (o.repeats < 1 || o.warmup < 0) fail_usage("--repeats must be at least 1 and --warmup at least 0");
  if (o.probe < 4 || o.probe > 512) fail_usage("--probe: resolution must be 4..512, got " + std::to_string(o.probe));
  if (o.window < 0 || !(o.small_change >= 0)) fail_usage("--window and --small-change must not be negative");
  s.base.width = w;
  s.base.height = h;
  s.train_frames = o.train;
  s.test_frames = test;
  s.seed = o.seed;
  s.probe_resolution = o.probe;
  s.measure.repeats = o.repeats;
  s.measure.warmup = o.warmup;
  s.measure.count = o.count;
  if (o.statistic != "median" && o.statistic != "min") fail_usage("--statistic: expected median or min, got '" + o.statistic + "'");
  s.measure.statistic = o.statistic == "min" ? frame::MeasureOptions::Statistic::Min : frame::MeasureOptions::Statistic::Median;
  s.correction = {.window = o.window, .small_change = o.small_change};
  if (o.form != "auto") {
    try {
      s.forms = {frame::parse_form(o.form)};
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--form: ") + e.what());
    }
  }
  if (!o.terms.empty()) {
    std::stringstream list(o.terms);
    for (std::string t; std::getline(list, t, ',');) {
      try {
        s.terms.push_back(frame::parse_term(t));
      } catch (const std::invalid_argument& e) {
        fail_usage(std::string("--terms: ") + e.what());
      }
    }
  }
  if (!s.terms.empty()) {
    bool amounts = true;
    for (const auto& t : s.terms) amounts = amounts && frame::nonnegative_term(t);
    if (o.form == "auto") s.forms = {amounts ? frame::Form::NonNegative : frame::Form::Log};
    if (s.forms.front() == frame::Form::NonNegative && !amounts)
      fail_usage("--terms: the nonnegative form takes plain amounts only (no log terms, no rotations)");
  }
  return s;
}

std::string fixed(double v, int d) { return std::isfinite(v) ? format_fixed(v, d) : "-"; }

// The device's work-group schedule, stored with the run so --recompute computes est_samples_busiest as
// the run did.
nlohmann::json schedule_json(const scene::GroupSchedule& s) {
  return {{"group", {s.group_width, s.group_height}}, {"units", s.units}, {"dispatch", scene::to_string(s.dispatch)}};
}

// A run stored before the schedule was: one unit (est_samples_busiest = est_samples_ert).
scene::GroupSchedule stored_schedule(const nlohmann::json& settings, const std::string& where) {
  scene::GroupSchedule s;
  if (!settings.contains("schedule")) return s;
  try {
    const auto& j = settings.at("schedule");
    s.group_width = j.at("group").at(0).get<int>();
    s.group_height = j.at("group").at(1).get<int>();
    s.units = j.at("units").get<unsigned>();
    s.dispatch = scene::parse_group_dispatch(j.at("dispatch").get<std::string>());
  } catch (const std::exception& e) {
    throw Error(ErrorKind::Input, where + ": the run's stored schedule is unreadable: " + e.what());
  }
  return s;
}

// 1, 5 and 15 minute load averages: timings on a shared machine mean little without them.
nlohmann::json load_average() {
  double l[3] = {NAN, NAN, NAN};
  if (getloadavg(l, 3) != 3) return nullptr;
  return {l[0], l[1], l[2]};
}

void print_text(const FrameOptions& o, const frame::StudyResult& r, const std::string& device, const std::string& run_uuid,
                const nlohmann::json& settings) {
  std::printf("%s on %s: train %zu random frames (seed %llu), test %zu %s frames (seed %llu), image %s, run %s\n",
              o.volume.c_str(), device.c_str(), r.train.size(), static_cast<unsigned long long>(o.seed), r.test.size(),
              o.sequence.c_str(), static_cast<unsigned long long>(o.seed + 1), o.image.c_str(), run_uuid.c_str());
  std::printf("load average %s at the start, %s at the end; R^2 on frame times in ms; error = median "
              "|predicted - measured| / measured\n",
              settings["load_average_start"].dump().c_str(), settings["load_average_end"].dump().c_str());
  Table t({"model", "train R^2", "test R^2", "train error", "test error", "negative", "floored"});
  auto row = [&](const std::string& name, const frame::Scores& tr, const frame::Scores& te) {
    t.add({name, fixed(tr.r2, 3), fixed(te.r2, 3), fixed(100 * tr.median_rel_error, 1) + " %",
           fixed(100 * te.median_rel_error, 1) + " %", std::to_string(te.negative), std::to_string(te.floored)});
  };
  row("volperf (" + frame::to_string(r.model.spec().form) + " form, floor, correction)", r.train_scores, r.test_scores);
  row("volperf without correction", r.train_scores, r.test_uncorrected);
  row("thesis OLS (rot x/y, depth, footprint, alpha)", r.thesis_train, r.thesis_test_scores);
  t.print();
  const double cost = r.feature_us + r.predict_us;
  std::printf("\ncost per frame (medians): features %.1f us + prediction %.2f us = %.1f us = %.3f %% of the median frame "
              "(%.2f ms); per transfer-function change %.0f us\n",
              r.feature_us, r.predict_us, cost, r.median_frame_ms > 0 ? 100 * cost / (r.median_frame_ms * 1e3) : 0.0,
              r.median_frame_ms, r.tf_us);
  int corrected = 0;
  for (const auto& p : r.test_predictions) corrected += p.correction.applied;
  std::printf("timing spread: median MAD / median of the repeats %.1f %% (frame time = %s of %d)\n", 100 * r.timing_spread,
              o.statistic.c_str(), o.repeats);
  std::printf("error correction applied to %d of %zu test frames (window %d, small change <= %.2f of the training range)\n",
              corrected, r.test.size(), o.window, o.small_change);
  std::printf("\nmodel (%s form): %s = %.4g", frame::to_string(r.model.spec().form).c_str(),
              r.model.spec().form == frame::Form::Log ? "log(ms)" : "ms", r.model.fit_result().coefficients[0]);
  for (std::size_t j = 0; j < r.model.spec().terms.size(); ++j)
    std::printf(" %+.4g %s", r.model.fit_result().coefficients[Eigen::Index(j) + 1], r.model.spec().terms[j].name().c_str());
  std::printf("; floor %.3f ms\n", r.model.floor_ms());
  for (const auto& sel : r.form_selections.empty() ? std::vector<frame::Selection>{r.selection} : r.form_selections) {
    std::printf("%s form, terms by leave-one-out R^2:", frame::to_string(sel.spec.form).c_str());
    for (const auto& s : sel.path) std::printf(" %s %.3f", s.term.empty() ? "(given)" : s.term.c_str(), s.loo_r2);
    std::printf("\n");
  }
  std::printf("\nablation (thesis Tables 4.2-4.4)\n");
  Table a({"group", "model", "train n", "train R^2", "test R^2", "test error", "negative"});
  for (const auto& x : r.ablation)
    a.add({x.group, x.model, std::to_string(x.train_frames), fixed(x.train_r2, 3), fixed(x.test_r2, 3),
           fixed(100 * x.test_median_rel_error, 1) + " %", std::to_string(x.test_negative)});
  a.print();
}

void run_frame(const Globals& g, const FrameOptions& o) {
  frame::StudyOptions s = study_options(o);  // usage errors before any file or device is touched
  const volume::Volume vol = volume::load(o.volume);
  const auto selected = device::select(device::discover(), o.device);
  const device::DeviceInfo& info = selected.front();
  render::check_fits_device(vol, info, false);
  device::Session session(info);
  if (!session.profiling()) throw Error(ErrorKind::NoDevice, "device '" + info.name + "' offers no OpenCL profiling timer");
  render::Renderer renderer(session, vol);
  auto db = store::Database::open(g.db_path);

  store::RunStart start;
  start.kind = "frame";
  start.kernel_hash = device::kernel_source_hash();
  start.device_id = collect::upsert_device(db, info);
  start.build_options = renderer.build_options(s.base);
  start.platform = info.platform_name;
  start.driver_version = info.driver_version;
  start.seed = std::int64_t(o.seed);
  start.parameters = {{"volume", o.volume}, {"sequence", o.sequence}, {"train", s.train_frames}, {"test", s.test_frames},
                      {"image", o.image}, {"repeats", o.repeats}, {"warmup", o.warmup}, {"probe", o.probe},
                      {"window", o.window}, {"small_change", o.small_change}, {"terms", o.terms},
                      {"form", o.form}, {"statistic", o.statistic}};
  start.parameters["schedule"] = schedule_json(renderer.group_schedule(s.base));
  start.parameters["load_average_start"] = load_average();
  const store::RunRow run = store::begin_run(db, start);
  s.progress = [](const std::string& what, int done, int total) {
    log::progress(what + ": render " + std::to_string(done) + " of " + std::to_string(total));
  };
  frame::StudyResult r;
  try {
    r = frame::run_study(renderer, s);
    log::progress_done();
    const std::int64_t volume_id = collect::upsert_volume(db, vol, volume::compute_stats(vol));
    frame::store_frames(db, run.run_id, volume_id, {"train", frame::SequenceKind::Random, o.seed}, r.train, r.train_predictions);
    frame::store_frames(db, run.run_id, volume_id, {"test", s.test_kind, o.seed + 1}, r.test, r.test_predictions);
    frame::store_model(db, run.run_id, r.model, r.test_scores.r2, r.test_scores.median_rel_error);
    frame::store_model(db, run.run_id, r.thesis, r.thesis_test_scores.r2, r.thesis_test_scores.median_rel_error);
    if (!o.csv.empty()) frame::write_csv(r, o.csv);
    start.parameters["load_average_end"] = load_average();
    store::set_run_parameters(db, run.run_id, start.parameters);
    store::finish_run(db, run.run_id, "complete");
  } catch (const std::exception& e) {
    log::progress_done();
    store::finish_run(db, run.run_id, "failed", std::string(e.what()));
    throw;
  }
  if (g.json) {
    nlohmann::json doc = frame::study_json(r);
    doc["run_uuid"] = run.uuid;
    doc["volume"] = {{"path", o.volume}, {"name", vol.name}, {"dims", vol.dims}};
    doc["device"] = {{"selector", info.selector()}, {"name", info.name}, {"type", device::to_string(info.type)}};
    doc["settings"] = start.parameters;
    return print_json(doc);
  }
  print_text(o, r, info.name, run.uuid, start.parameters);
}

// Refits a stored run's frames with this invocation's model options (terms, form, correction, statistic):
// no device, no rendering, the database only read. The run's own settings (volume, image, sequence) are
// reported from what it stored.
void refit_frame(const Globals& g, FrameOptions o) {
  frame::StudyOptions s = study_options(o);
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  const auto stored = o.refit == "latest" ? store::latest_complete_frame_run(db) : store::find_frame_run(db, o.refit);
  if (!stored)
    throw Error(ErrorKind::Input, g.db_path + ": no " + (o.refit == "latest" ? "complete frame run" : "frame run '" + o.refit + "'"));
  const std::string uuid = stored->uuid;
  nlohmann::json settings = nlohmann::json::parse(stored->parameters);
  frame::StudyResult r;
  r.train = frame::load_frames(db, uuid, "train", s.measure.statistic);
  r.test = frame::load_frames(db, uuid, "test", s.measure.statistic);
  if (o.train_given) {
    // The first N stored training frames: the same frames a run with --train N would have measured (the
    // random sequence's frame i depends on the seed and i only), so training sizes compare on the same test frames.
    if (std::size_t(o.train) > r.train.size())
      throw Error(ErrorKind::Input, g.db_path + ": frame run " + uuid + " holds " + std::to_string(r.train.size()) +
                                           " training frames, fewer than --train " + std::to_string(o.train));
    r.train.resize(std::size_t(o.train));
  }
  if (r.train.size() < 10 || r.test.size() < 2)
    throw Error(ErrorKind::Input, g.db_path + ": frame run " + uuid + " holds " + std::to_string(r.train.size()) +
                                         " training and " + std::to_string(r.test.size()) + " test frames, too few to refit");
  if (!o.recompute.empty()) {
    const volume::Volume source = volume::load(o.recompute);
    // The run's own probe resolution unless one is given (the features must be those the run would compute).
    const int probe = o.probe_given ? o.probe : settings.value("probe", o.probe);
    const scene::GroupSchedule schedule = stored_schedule(settings, g.db_path);
    frame::recompute_features(r.train, source, probe, schedule);
    frame::recompute_features(r.test, source, probe, schedule);
    settings["recomputed_features"] = {{"volume", o.recompute}, {"probe", probe}, {"schedule", schedule_json(schedule)}};
  }
  frame::analyse(r, s);
  if (!o.csv.empty()) frame::write_csv(r, o.csv);
  o.volume = settings.value("volume", std::string("?"));
  o.sequence = settings.value("sequence", std::string("?"));
  o.image = settings.value("image", std::string("?"));
  o.repeats = settings.value("repeats", int(r.train.front().kernel_ms.size()));
  settings["refit"] = {{"train", r.train.size()}, {"terms", o.terms}, {"form", o.form}, {"statistic", o.statistic}, {"window", o.window},
                       {"small_change", o.small_change}};
  if (g.json) {
    nlohmann::json doc = frame::study_json(r);
    doc["run_uuid"] = uuid;
    doc["refit"] = true;
    doc["settings"] = settings;
    return print_json(doc);
  }
  print_text(o, r, "(refit from " + g.db_path + ")", uuid, settings);
}

void setup_frame(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<FrameOptions>();
  CLI::App* cmd = parent.add_subcommand("frame", "Predict the next frame's time from cheap per-frame features (thesis 3.2)");
  auto* volume = cmd->add_option("--volume", o->volume, "volume file (.dat, .nhdr, .nrrd)");
  cmd->add_option("--refit", o->refit,
                  "refit a stored frame run (its UUID, or 'latest') with the model options given, without measuring")
      ->excludes(volume);
  cmd->add_option("--recompute", o->recompute,
                  "with --refit: recompute the stored frames' features from this volume file (the run's volume) with "
                  "today's pre-pass, without a device")
      ->check(CLI::ExistingFile);
  auto* train = cmd->add_option("--train", o->train, "frames of the random training sequence (with --refit: the first N stored ones)")
                    ->capture_default_str();
  cmd->add_option("--test", o->test, "frames of the test sequence (default 70 random, 144 realistic)");
  cmd->add_option("--sequence", o->sequence, "test sequence: random or realistic")->capture_default_str();
  cmd->add_option("--image", o->image, "image size WxH")->capture_default_str();
  cmd->add_option("--seed", o->seed, "training sequence seed (the test sequence uses seed + 1)")->capture_default_str();
  cmd->add_option("--device", o->device, "OpenCL device (index, P:D, fingerprint or name)");
  cmd->add_option("--csv", o->csv, "write every frame (measured, predicted, features) to this CSV file");
  cmd->add_option("--repeats", o->repeats, "timed renders per configuration (the median is used)")->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed renders per configuration first")->capture_default_str();
  auto* probe = cmd->add_option("--probe", o->probe, "feature pre-pass rays along the larger image side")->capture_default_str();
  cmd->add_option("--statistic", o->statistic, "a configuration's time: median of the repeats, or min (for a loaded machine)")
      ->capture_default_str();
  cmd->add_flag("--count-samples", o->count, "one more, untimed render per frame with the kernel's counters (CSV/JSON diagnostics)");
  cmd->add_option("--terms", o->terms, "model terms instead of the cross-validated choice, e.g. log(est_samples_ert),footprint");
  cmd->add_option("--form", o->form, "model form: auto (the better of nonnegative and log by cross-validation), nonnegative, log or linear")
      ->capture_default_str();
  cmd->add_option("--window", o->window, "error correction: residuals averaged (0: off)")->capture_default_str();
  cmd->add_option("--small-change", o->small_change, "error correction: largest change of a feature the model uses, the camera or alpha, as a fraction of its training range")
      ->capture_default_str();
  cmd->callback([&g, o, probe, train] {
    o->probe_given = probe->count() > 0;
    o->train_given = train->count() > 0;
    if (!o->recompute.empty() && o->refit.empty()) fail_usage("frame: --recompute needs --refit RUN");
    if (!o->refit.empty()) return refit_frame(g, *o);
    if (o->volume.empty()) fail_usage("frame: --volume FILE is required (or --refit RUN to refit stored frames)");
    run_frame(g, *o);
  });
}

VOLPERF_COMMAND("frame", setup_frame);

}  // namespace
}  // namespace volperf::cli
