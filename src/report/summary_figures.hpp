#pragma once
// The collection report's figures as data, shared by the HTML (charts) and Markdown (tables) writers.
#include <string>
#include <vector>

#include "report/summary.hpp"
#include "report/svg.hpp"

namespace volperf::report {

// The held-out prediction of a validation for one (device, workload) pair, NaN when it has none.
double held_out_ms(const model::Validation& v, const model::Dataset& data, int device, int workload);
// The measured time of a pair, NaN when it was not collected.
double measured_ms(const model::Dataset& data, int device, int workload);

// Devices that ran any collected volume, in name order.
std::vector<int> devices_in_order(const Summary& s);

struct Comparison {        // thesis Fig. 4.9: one volume, every device
  std::string volume;
  std::vector<int> devices;
  std::vector<svg::Series> series;  // "measured" first, then held-out predictions of the compared models
  std::vector<std::string> silent;  // compared models with no prediction for any of these devices
};
Comparison compare_volume(const Summary& s, int workload);

svg::BarChart average_times_chart(const Summary& s);                        // Fig. 4.8
svg::BarChart comparison_chart(const Summary& s, const Comparison& c);      // Fig. 4.9
svg::BarChart error_per_gpu_by_volume(const Summary& s, const model::Validation& v);  // Fig. 4.11
svg::BarChart error_per_gpu_by_model(const Summary& s, model::Scheme scheme);       // every model

std::string volume_label(const model::Workload& w);  // "hydrogen_atom (128^3)"

}  // namespace volperf::report
