// The answer of a split plan: which N of each GPU, filters, ranking and the one-line message.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/util.hpp"
#include "plan/rows.hpp"
#include "plan/split_plan.hpp"

namespace volperf::plan {
namespace {

const SplitRow* choose(const std::vector<SplitRow>& rows, bool automatic, bool has_target) {
  if (rows.empty()) return nullptr;
  if (!automatic) return &rows.front();
  for (const auto& r : rows)
    if (r.row.memory.fits && (has_target ? r.row.meets_target : true)) return &r;
  const SplitRow* fastest = nullptr;
  for (const auto& r : rows)
    if (r.row.memory.fits && (!fastest || r.row.predicted_ms < fastest->row.predicted_ms)) fastest = &r;
  return fastest;
}

// A GPU that holds a part at no N within the limit: its figures, no time.
SplitRow no_fit(const CatalogGpu& g, const SplitOption& largest) {
  SplitRow s;
  s.row.name = g.name, s.row.vendor = g.vendor, s.row.architecture = g.architecture, s.row.source = "catalog";
  s.row.vram_gb = g.vram_gb;
  s.row.memory = check_memory(largest.need, g.vram_gb * 1e9, std::nullopt);
  s.row.interval_basis = "none";
  s.row.detail = "a part of " + std::to_string(largest.gpus) + " needs " + format_size(largest.need.total()) +
                 ", more than " + format_size(s.row.memory.usable_bytes) + " usable";
  s.link = interconnect_of(g);
  s.unit_price = g.price_usd.value_or(model::missing);
  return s;
}

}  // namespace

void finish_split(SplitPlanResult& out, std::map<std::string, std::vector<SplitRow>>& by_gpu,
                  const std::vector<std::string>& order, const std::vector<CatalogGpu>& catalog) {
  const PlanRequest& q = out.request;
  const bool automatic = !out.gpus;
  const SplitOption* last = nullptr;  // the largest N tried that was split
  for (const auto& o : out.options)
    if (!o.split.parts.empty()) last = &o;
  std::vector<SplitRow> rows;
  for (const auto& key : order) {
    const SplitRow* c = choose(by_gpu[key], automatic, q.budget_ms.has_value());
    if (c) rows.push_back(*c);
    else if (automatic && last && key.rfind("catalog/", 0) == 0) {
      for (const auto& g : catalog)
        if ("catalog/" + g.name == key) rows.push_back(no_fit(g, *last));
    }
  }
  if (automatic && last)  // GPUs no N answered at all (no part fitted anywhere)
    for (const auto& g : catalog)
      if (!by_gpu.count("catalog/" + g.name) && (!q.vendor || util::to_lower(g.vendor) == util::to_lower(*q.vendor)))
        rows.push_back(no_fit(g, *last));
  std::vector<SplitRow> kept;
  for (auto& r : rows) {
    if (q.max_price && (!r.row.price_usd || *r.row.price_usd > *q.max_price)) {
      ++out.filtered_out;
      continue;
    }
    kept.push_back(std::move(r));
  }
  std::stable_sort(kept.begin(), kept.end(), [](const SplitRow& a, const SplitRow& b) {
    const bool ta = a.gpus > 0 && a.row.predicted_ms > 0, tb = b.gpus > 0 && b.row.predicted_ms > 0;
    if (ta != tb) return ta;
    return ta && a.row.predicted_ms < b.row.predicted_ms;
  });
  std::size_t answered = 0, meeting = 0;
  const SplitRow* cheapest = nullptr;
  for (const auto& r : kept) {
    answered += r.gpus > 0;
    if (!r.row.meets_target) continue;
    ++meeting;
    if (r.row.price_usd && (!cheapest || *r.row.price_usd < *cheapest->row.price_usd)) cheapest = &r;
  }
  const std::string limit = automatic ? "up to " + std::to_string(max_split_gpus) : std::to_string(*out.gpus);
  const std::string image = std::to_string(q.width) + "x" + std::to_string(q.height);
  if (answered == 0) {
    out.message = q.label + " at " + image + " fits no number of GPUs " + (automatic ? "up to " : "= ") +
                  (automatic ? std::to_string(max_split_gpus) : std::to_string(*out.gpus));
    if (last) out.message += ": each of " + std::to_string(last->gpus) + " parts needs " + format_size(last->need.total());
  } else if (!q.budget_ms) {
    const auto& f = kept.front();
    out.message = "Ranked " + std::to_string(answered) + " devices for " + q.label + " at " + image + " with " + limit +
                  " GPUs each (no target given); fastest: " + std::to_string(f.gpus) + " x " + f.row.name + " at " +
                  ms_text(f.row.predicted_ms);
  } else {
    char target[64];
    std::snprintf(target, sizeof target, q.fps ? "%g fps" : "%g ms per frame", q.fps ? *q.fps : *q.budget_ms);
    out.message = std::to_string(meeting) + " of " + std::to_string(answered) + " meet " + target + " for " + q.label +
                  " at " + image + " with " + limit + " GPUs each";
    if (cheapest) {
      char price[32];
      std::snprintf(price, sizeof price, "$%.0f", *cheapest->row.price_usd);
      out.message += "; cheapest: " + std::to_string(cheapest->gpus) + " x " + cheapest->row.name + " (" + price +
                     ", " + ms_text(cheapest->row.predicted_ms) + ")";
    }
  }
  if (q.top && kept.size() > std::size_t(*q.top)) kept.resize(std::size_t(*q.top));
  out.rows = std::move(kept);
  out.warnings.push_back("compositing is not measured: binary-swap of RGBA float images over a link inferred from the "
                         "catalog (figures in each row), its error assumed 100 % and added to the interval");
  out.warnings.push_back(out.resident ? "the parts are assumed resident: no upload in the frame time (--not-resident adds it)"
                                      : "each frame uploads every part (--not-resident): part bytes / link bandwidth");
  if (!q.content_hash)  // --file-size: no scene
    out.warnings.push_back("--file-size: each part is timed by the size model as a volume of its own size filling the "
                           "image, all parts alike (imbalance 1): an upper bound, since in the whole volume's camera a "
                           "part covers a fraction of the image");
}

}  // namespace volperf::plan
