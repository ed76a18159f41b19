// The rows of one N of a split plan: the slowest part's row from its plan, plus compositing and upload.
#include <algorithm>
#include <cmath>
#include <map>

#include "plan/split_plan.hpp"

namespace volperf::plan {
namespace {

std::string key_of(const PlanRow& r) { return r.source + "/" + r.name; }

Interconnect link_of(const PlanRow& row, const std::map<std::string, const CatalogGpu*>& by_name) {
  const auto g = by_name.find(row.name);
  return g == by_name.end() ? assumed_interconnect() : interconnect_of(*g->second);
}

}  // namespace

std::vector<SplitRow> split_rows(const SplitOption& option, const PlanResult* single, const std::vector<CatalogGpu>& catalog,
                                 const PlanRequest& request, bool resident) {
  std::vector<SplitRow> out;
  if (!option.plan) return out;
  std::map<std::string, const CatalogGpu*> by_name;
  for (const auto& g : catalog) by_name[g.name] = &g;
  std::map<std::string, const PlanRow*> single_rows;
  if (single)
    for (const auto& r : single->rows) single_rows[key_of(r)] = &r;
  const int n = option.gpus;
  const double imbalance = n == 1 || !std::isfinite(option.plan->parts.imbalance_median) ? 1.0
                                                                                          : option.plan->parts.imbalance_median;
  for (const PlanRow& base : option.plan->rows) {
    SplitRow s;
    s.row = base;
    s.gpus = n;
    s.link = link_of(base, by_name);
    s.part_ms = base.predicted_ms;
    s.imbalance = imbalance;
    s.mean_part_ms = s.part_ms / imbalance;
    s.composite_ms = compositing_cost(n, request.width, request.height, s.link).ms;
    s.upload_ms = upload_ms(option.need.volume, s.link);
    const double extra = s.composite_ms + (resident ? 0.0 : s.upload_ms);
    const double frame = s.part_ms + extra;
    PlanRow& r = s.row;
    if (n > 1 || !resident) {
      r.predicted_ms = frame;
      if (std::isfinite(base.low_ms) && base.predicted_ms > 0) {
        double low = base.low_ms / base.predicted_ms, high = base.high_ms / base.predicted_ms;
        // Never tighter than the one-GPU answer: its band (widened where its size was extrapolated) is the floor.
        const auto one = single_rows.find(key_of(base));
        if (one != single_rows.end() && std::isfinite(one->second->low_ms) && one->second->predicted_ms > 0) {
          low = std::min(low, one->second->low_ms / one->second->predicted_ms);
          high = std::max(high, one->second->high_ms / one->second->predicted_ms);
        }
        // The unmeasured terms' assumed error, in log space, in proportion to their share of the frame.
        const double widen = 1 + compositing_relative_error * extra / frame;
        r.low_ms = frame * low / widen;
        r.high_ms = frame * high * widen;
      }
      r.confidence = model::missing;  // the calibrated band's probability is for one part, not the frame
      r.wide_interval = r.high_ms > wide_interval_ratio * r.low_ms;
      r.detail = "slowest of " + std::to_string(n) + " parts: " + base.detail;
    }
    // Memory per GPU: the largest part, its bricks, the image and the buffer the composite is received into.
    r.memory.needed_bytes = option.need.total();
    r.memory.fits = r.memory.needed_bytes <= r.memory.usable_bytes;
    if (r.price_usd) {
      s.unit_price = *r.price_usd;
      r.price_usd = *r.price_usd * n;
      r.fps_per_dollar = 1000.0 / r.predicted_ms / *r.price_usd;
    }
    const auto& budget = request.budget_ms;
    r.meets_target = budget && (r.wide_interval ? r.high_ms : r.predicted_ms) <= *budget && r.memory.fits;
    const std::pair<double, const char*> terms[] = {{s.mean_part_ms, "work"},
                                                    {s.part_ms - s.mean_part_ms, "imbalance"},
                                                    {s.composite_ms, "compositing"},
                                                    {resident ? 0.0 : s.upload_ms, "upload"}};
    s.dominant = std::max_element(std::begin(terms), std::end(terms))->second;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace volperf::plan
