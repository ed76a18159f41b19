// plan --gpus: the JSON document and the text table of a split plan.
#include <cmath>
#include <cstdio>

#include "cli/command.hpp"
#include "cli/plan_output.hpp"
#include "core/json_number.hpp"

namespace volperf::cli {
namespace {

using nlohmann::json;

std::string ms(double v) {
  if (!std::isfinite(v)) return "-";
  return format_fixed(v, v >= 100 ? 0 : v >= 10 ? 1 : v >= 1 ? 2 : 3);
}

std::string fps_per_dollar(double v) {  // three significant digits: N x a price makes it small
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

json part_json(const plan::SplitOption& o, std::size_t p, double bytes_per_voxel) {
  const auto& part = o.split.parts[p];
  json j = {{"index", p}, {"lo", part.lo}, {"hi", part.hi}, {"voxels", part.voxels()},
            {"bytes", double(part.voxels()) * bytes_per_voxel}};
  if (p < o.part_work.size()) {
    const auto& w = o.part_work[p];
    j["rays"] = w.rays, j["samples"] = w.samples, j["bricks_visited"] = w.bricks_visited;
    j["working_set_bytes"] = w.working_set_bytes;
  }
  if (o.plan && p < o.plan->parts.ms.size()) {  // each measured device's predicted time of this part
    json by_device = json::object();
    for (std::size_t d = 0; d < o.plan->parts.devices.size(); ++d)
      by_device[o.plan->parts.devices[d]] = json_number(o.plan->parts.ms[p][d]);
    j["predicted_ms"] = by_device;
  }
  return j;
}

json option_json(const plan::SplitOption& o, double bytes_per_voxel) {
  json parts = json::array();
  for (std::size_t p = 0; p < o.split.parts.size(); ++p) parts.push_back(part_json(o, p, bytes_per_voxel));
  json j = {{"gpus", o.gpus},
            {"answered", o.plan.has_value()},
            {"refused", o.refused.empty() ? json(nullptr) : json(o.refused)},
            {"largest_part", o.split.parts.empty() ? json(nullptr) : json(o.largest)},
            {"memory_per_gpu_bytes", o.need.total()},
            {"part_volume_bytes", o.need.volume},
            {"estimate_ms", json_number(o.estimate_ms)},
            {"parts", parts}};
  if (o.plan) {
    j["imbalance_median"] = json_number(o.gpus == 1 ? 1.0 : o.plan->parts.imbalance_median);
    j["slowest_part"] = o.gpus == 1 ? json(0) : json(o.plan->parts.slowest);
    j["imbalance_by_device"] = o.plan->parts.imbalance;
  }
  return j;
}

}  // namespace

json split_plan_json(const plan::SplitPlanResult& r) {
  const plan::PlanResult* first = r.first_plan();
  json doc = first ? plan_json(*first) : json::object();
  const auto& q = r.request;
  // The request as asked (a first plan of N > 1 would show its part's shape).
  doc["request"]["volume"] = q.label;
  doc["request"]["file_bytes"] = q.shape.file_bytes;
  doc["request"]["dims"] = q.shape.dims ? json(*q.shape.dims) : json(nullptr);
  doc["request"]["max_price"] = q.max_price ? json(*q.max_price) : json(nullptr);
  doc["request"]["top"] = q.top ? json(*q.top) : json(nullptr);
  doc["request"]["gpus"] = r.gpus ? json(*r.gpus) : json("auto");
  if (!doc.contains("basis")) doc["basis"] = json::object();
  doc["basis"]["split_shape"] = r.shape_basis;  // "size only: ..." when --file-size gave no dimensions
  doc["request"]["resident"] = r.resident;
  const double bytes_per_voxel = q.shape.bits.value_or(8) / 8.0;
  json options = json::array();
  for (const auto& o : r.options) options.push_back(option_json(o, bytes_per_voxel));
  doc["split"] = {{"mode", r.gpus ? "fixed" : "auto"},
                  {"max_gpus", plan::max_split_gpus},
                  {"dims", r.dims},
                  {"shape_basis", r.shape_basis},
                  {"frame_rule", "slowest part + compositing (+ upload when not resident)"},
                  {"compositing", {{"method", "binary-swap, then a gather of the N-1 tiles to the display GPU"},
                                   {"bytes_per_pixel", plan::composite_bytes_per_pixel},
                                   {"measured", false},
                                   {"assumed_relative_error", plan::compositing_relative_error}}},
                  {"resident", r.resident},
                  {"options", options}};
  json rows = json::array();
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& s = r.rows[i];
    json row = plan_row_json(s.row, i + 1, q.budget_ms.has_value());
    row["gpus"] = s.gpus > 0 ? json(s.gpus) : json(nullptr);
    row["fits_some_n"] = s.gpus > 0;
    row["memory_per_gpu_bytes"] = s.row.memory.needed_bytes;
    row["unit_price_usd"] = json_number(s.unit_price);
    row["total_price_usd"] = row["price_usd"];
    row["part_ms"] = json_number(s.part_ms);
    row["mean_part_ms"] = json_number(s.mean_part_ms);
    row["imbalance"] = json_number(s.imbalance);
    row["composite_ms"] = json_number(s.composite_ms);
    row["upload_ms"] = json_number(s.upload_ms);
    row["dominant"] = s.dominant.empty() ? json(nullptr) : json(s.dominant);
    row["interconnect"] = {{"name", s.link.name}, {"gbs", s.link.gbs}, {"latency_us", s.link.latency_us},
                           {"host_gbs", s.link.host_gbs},
                           {"basis", s.link.basis}};
    rows.push_back(row);
  }
  doc["rows"] = rows;
  doc["count"] = r.rows.size();
  doc["filtered_out"] = r.filtered_out;
  doc["message"] = r.message;
  doc["warnings"] = r.warnings;
  return doc;
}

void print_split_plan(const plan::SplitPlanResult& r) {
  const auto& q = r.request;
  std::printf("plan: %s at %dx%d, %s GPUs per kind", q.label.c_str(), q.width, q.height,
              r.gpus ? std::to_string(*r.gpus).c_str() : ("auto, up to " + std::to_string(plan::max_split_gpus)).c_str());
  if (q.budget_ms) std::printf(", target %s ms per frame", ms(*q.budget_ms).c_str());
  std::printf("\nsplit: kd-split of %ux%ux%u (%s); frame = slowest part + binary-swap compositing%s\n", r.dims[0],
              r.dims[1], r.dims[2], r.shape_basis.c_str(), r.resident ? " (parts resident)" : " + upload of the part");
  if (const plan::PlanResult* p = r.first_plan())
    std::printf("basis: %s; volume step: %s\n", p->basis.note.c_str(), p->basis.volume_step.c_str());
  for (const auto& o : r.options)
    if (!o.refused.empty()) std::printf("N = %d not answered: %s\n", o.gpus, o.refused.c_str());
  std::printf("\n");
  Table t({"#", "device", "N", "ms", "80 % interval", "fps", "meets", "GB/GPU", "fits", "USD total", "fps/$",
           "dominant", "composite ms", "link"});
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& s = r.rows[i];
    const auto& row = s.row;
    const bool answered = s.gpus > 0;
    t.add({std::to_string(i + 1), row.name, answered ? std::to_string(s.gpus) : "none <= 64", ms(row.predicted_ms),
           std::isfinite(row.low_ms) ? ms(row.low_ms) + " - " + ms(row.high_ms) : "-",
           answered ? format_fixed(1000.0 / row.predicted_ms, 1) : "-",
           q.budget_ms ? (row.meets_target ? "yes" : "no") : "-", format_fixed(row.memory.needed_bytes / 1e9, 2),
           row.memory.fits ? "yes" : "NO", row.price_usd ? format_fixed(*row.price_usd, 0) : "-",
           std::isfinite(row.fps_per_dollar) ? fps_per_dollar(row.fps_per_dollar) : "-",
           s.dominant.empty() ? "-" : s.dominant, ms(s.composite_ms), s.link.name});
  }
  if (!t.empty()) t.print();
  std::printf("\n%s\n", r.message.c_str());
}

}  // namespace volperf::cli
