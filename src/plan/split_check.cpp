#include "plan/split_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <tuple>

#include "core/stats.hpp"
#include "model/model.hpp"
#include "plan/split_step.hpp"

namespace volperf::plan {
namespace {

double mean(const std::vector<double>& v) {
  return v.empty() ? model::missing : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

// One part as an unseen workload: its counted work in the frame of the whole configuration (the part is
// seen through the whole volume's camera, so it keeps the configuration's sampling density and image).
model::Workload part_workload(const store::SplitPartRow& part, const model::Workload& whole,
                              const model::FrameWork& frame) {
  model::Workload w;
  w.name = whole.name + " part";
  w.family = whole.family;
  w.source = whole.source;
  w.bytes = double(part.bytes);
  w.voxels = double(part.voxels);
  w.rays = part.rays.value_or(model::missing);
  w.samples = part.samples.value_or(model::missing);
  w.working_set = part.working_set_bytes.value_or(model::missing);
  model::FrameWork f = frame;
  f.rays = w.rays;
  f.samples = w.samples;
  f.bricks_visited = part.bricks_visited.value_or(model::missing);
  f.working_set_bytes = w.working_set;
  f.ms = model::missing;
  w.frames = {f};
  w.frames_scale = whole.frames_scale;
  return w;
}

// Whether a check has both the measured slowest part and `prediction` of it, and log(measured / prediction).
using Prediction = double SplitCheck::*;
bool both(const SplitCheck& c, Prediction p = &SplitCheck::predicted_slowest_ms) {
  return c.*p > 0 && c.measured_slowest_ms > 0;
}
double log_error(const SplitCheck& c, Prediction p = &SplitCheck::predicted_slowest_ms) {
  return std::log(c.measured_slowest_ms / c.*p);
}

}  // namespace

std::vector<SplitCheck> split_checks(const std::vector<store::SplitResult>& splits, const model::Dataset& data,
                                     std::string& note) {
  std::vector<SplitCheck> out;
  // (device, volume, parts) -> the splits of its configurations.
  std::map<std::tuple<std::string, std::string, int>, std::vector<const store::SplitResult*>> groups;
  for (const auto& s : splits) groups[{s.device_fingerprint, s.volume_name, s.parts}].push_back(&s);
  std::map<std::string, std::unique_ptr<model::Model>> fits;  // by held-out volume: fitted on the others
  std::vector<std::string> skipped;
  for (const auto& [key, members] : groups) {
    const auto& [fingerprint, volume, parts] = key;
    const int w = data.find_workload(volume, "collected");
    const auto device = std::find_if(data.devices.begin(), data.devices.end(),
                                     [&](const model::Device& d) { return d.key == fingerprint; });
    SplitCheck c;
    c.volume = volume;
    c.parts = parts;
    c.device = device == data.devices.end() ? fingerprint : device->name;
    std::vector<double> slowest, imbalance, composite, unsplit, predicted, predicted_imbalance;
    auto measured = [&](const store::SplitResult& s) {
      slowest.push_back(s.slowest_ms);
      if (s.mean_part_ms > 0) imbalance.push_back(s.slowest_ms / s.mean_part_ms);
      composite.push_back(s.composite_ms);
      if (s.unsplit_ms) unsplit.push_back(*s.unsplit_ms);
    };
    if (w >= 0 && device != data.devices.end()) {
      auto& fit = fits[volume];
      if (!fit) {
        fit = model::make_model("work-rates");
        std::vector<std::size_t> rows;
        for (std::size_t i = 0; i < data.rows.size(); ++i)
          if (data.rows[i].workload != w) rows.push_back(i);
        fit->fit(data, rows, {model::Scheme::UnseenVolume});
      }
      const model::Workload& whole = data.workloads[std::size_t(w)];
      for (const auto* s : members) {
        // By sequence position, not by index: a failed configuration leaves no frame behind.
        const auto frame = std::find_if(whole.frames.begin(), whole.frames.end(),
                                        [&](const model::FrameWork& f) { return f.seq == s->seq; });
        if (frame == whole.frames.end()) continue;
        std::vector<double> ms;
        for (const auto& part : s->part) {
          // As the plan predicts a part (plan/split_step.hpp): its work, and the measured empty frame.
          const model::Workload one = part_workload(part, whole, *frame);
          const double work = fit->predict_ms(*device, one);
          ms.push_back(part_time_ms(std::size_t(parts), work, fit->predict_ms(*device, without_work(one)),
                                    device->empty_frame_ms));
        }
        if (ms.empty() || !std::all_of(ms.begin(), ms.end(), [](double x) { return x > 0; })) continue;
        const double top = *std::max_element(ms.begin(), ms.end());
        predicted.push_back(top);
        predicted_imbalance.push_back(top / mean(ms));
        measured(*s);
      }
    }
    if (predicted.empty()) {
      skipped.push_back(volume + " (" + std::to_string(parts) + " parts)");
      for (const auto* s : members) measured(*s);
    }
    c.configs = int(members.size());
    c.predicted_configs = int(predicted.size());
    c.measured_slowest_ms = mean(slowest);
    c.measured_imbalance = mean(imbalance);
    c.composite_ms = mean(composite);
    c.unsplit_ms = mean(unsplit);
    c.predicted_slowest_ms = mean(predicted);
    c.predicted_imbalance = mean(predicted_imbalance);
    out.push_back(c);
  }
  calibrate_leaving_volume_out(out);
  if (!skipped.empty()) {
    note = "not predicted (no counted work of the other volumes on that device, or of the configuration):";
    for (const auto& s : skipped) note += " " + s;
  }
  return out;
}

namespace {

// log(measured / prediction) of the slowest part, sorted, over the checks that have both.
std::vector<double> sorted_log_errors(const std::vector<SplitCheck>& checks, Prediction prediction) {
  std::vector<double> out;
  for (const auto& c : checks)
    if (both(c, prediction)) out.push_back(log_error(c, prediction));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<double> split_log_errors(const std::vector<SplitCheck>& checks) {
  return sorted_log_errors(checks, &SplitCheck::predicted_slowest_ms);
}

std::map<std::string, double> split_calibration(const std::vector<SplitCheck>& checks) {
  std::map<std::string, std::vector<double>> by_device;
  for (const auto& c : checks)
    if (both(c)) by_device[c.device].push_back(log_error(c));
  std::map<std::string, double> out;
  for (const auto& [device, errors] : by_device)
    if (errors.size() >= min_calibration_groups) out[device] = std::exp(stats::median(errors));
  return out;
}

void calibrate_leaving_volume_out(std::vector<SplitCheck>& checks) {
  for (auto& c : checks) {
    c.calibrated_slowest_ms = model::missing;
    if (!both(c)) continue;
    std::vector<double> others;
    for (const auto& o : checks)
      if (both(o) && o.device == c.device && o.volume != c.volume) others.push_back(log_error(o));
    if (others.size() + 1 >= min_calibration_groups) c.calibrated_slowest_ms = c.predicted_slowest_ms * std::exp(stats::median(others));
  }
}

std::vector<double> calibrated_split_log_errors(const std::vector<SplitCheck>& checks) {
  return sorted_log_errors(checks, &SplitCheck::calibrated_slowest_ms);
}

}  // namespace volperf::plan
