#include "cli/plan_output.hpp"

#include <cmath>
#include <cstdio>

#include "cli/command.hpp"
#include "core/json_number.hpp"

namespace volperf::cli {
namespace {

template <class T>
nlohmann::json optional(const std::optional<T>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

std::string ms(double v) {
  if (!std::isfinite(v)) return "-";
  return format_fixed(v, v >= 100 ? 0 : v >= 10 ? 1 : v >= 1 ? 2 : 3);
}

}  // namespace

std::string percent_cell(double p) { return std::isfinite(p) ? format_fixed(100 * p, 0) + " %" : "-"; }

nlohmann::json plan_row_json(const plan::PlanRow& r, std::size_t rank, bool has_target) {
  return {{"rank", rank},
          {"gpu", r.name},
          {"vendor", r.vendor},
          {"architecture", r.architecture},
          {"device_type", r.device_type},
          {"source", r.source},
          {"predicted_ms", json_number(r.predicted_ms)},
          {"low_ms", json_number(r.low_ms)},
          {"high_ms", json_number(r.high_ms)},
          {"interval_basis", r.interval_basis},
          {"wide_interval", r.wide_interval},
          {"fps", json_number(1000.0 / r.predicted_ms)},
          {"meets_target", has_target ? nlohmann::json(r.meets_target) : nlohmann::json(nullptr)},
          {"confidence", json_number(r.confidence)},
          {"vram_gb", json_number(r.vram_gb)},
          {"vram_needed_gb", r.memory.needed_bytes / 1e9},
          {"vram_ok", r.memory.fits},
          {"single_allocation_ok", r.memory.single_alloc},
          {"price_usd", optional(r.price_usd)},
          {"fps_per_dollar", json_number(r.fps_per_dollar)},
          {"model", r.model},
          {"detail", r.detail},
          {"extrapolated", !r.extrapolation.empty()},
          {"extrapolation", r.extrapolation}};
}

namespace {

nlohmann::json error_json(const plan::ErrorSource& e) {
  return {{"kind", e.kind},       {"description", e.description}, {"model", e.model},
          {"data", e.data},       {"devices", e.devices},         {"timings", e.timings},
          {"errors", e.errors},   {"median_rel_error", json_number(e.median_rel_error)},
          {"transfer", e.transfer}, {"coverage_80", json_number(e.coverage_80)},
          {"cached", e.from_cache}, {"cv_ms", e.cv_ms}};
}

}  // namespace

nlohmann::json plan_json(const plan::PlanResult& r) {
  const auto& q = r.request;
  nlohmann::json dims = q.shape.dims ? nlohmann::json(*q.shape.dims) : nlohmann::json(nullptr);
  nlohmann::json request = {{"volume", q.label},
                            {"file_bytes", q.shape.file_bytes},
                            {"dims", dims},
                            {"bits", optional(q.shape.bits)},
                            {"image", {q.width, q.height}},
                            {"fps", optional(q.fps)},
                            {"budget_ms", optional(q.budget_ms)},
                            {"vendor", optional(q.vendor)},
                            {"max_price", optional(q.max_price)},
                            {"top", optional(q.top)},
                            {"coverage", q.coverage}};
  nlohmann::json errors = nlohmann::json::array(), candidates = nlohmann::json::array();
  for (const auto& e : r.basis.errors) errors.push_back(error_json(e));
  for (const auto& c : r.basis.candidates)
    candidates.push_back({{"model", c.model}, {"median_rel_error", json_number(c.median_rel_error)},
                          {"predicted", c.predicted}, {"rows", c.rows}, {"cached", c.from_cache}});
  nlohmann::json basis = {{"method", r.basis.method},
                          {"model", r.basis.model},
                          {"measured_devices", r.basis.measured_devices},
                          {"measured_gpus", r.basis.measured_gpus},
                          {"measured", r.basis.measured},
                          {"validated", r.basis.validated},
                          {"note", r.basis.note},
                          {"volume_measured", r.basis.workload_measured},
                          {"volume_step", r.basis.volume_step},
                          {"size_fit", r.basis.volume_step},  // the old name of volume_step, kept for scripts
                          {"volume_basis", r.basis.volume_basis},
                          {"volume_basis_note", r.basis.volume_basis_note},
                          {"extrapolation_note", r.basis.extrapolation_note},
                          {"work_estimate_ms", json_number(r.basis.work_estimate_ms)},
                          {"work_model_ms", json_number(r.basis.work_model_ms)},
                          {"errors", errors},
                          {"candidates", candidates},
                          {"collected_pixels", json_number(r.basis.collected_pixels)},
                          {"image_rule", "time proportional to image pixels"},
                          {"vram_rule", "volume (uint8: 1 byte, uint16 and float: 2 bytes per voxel) + one byte per "
                                        "16^3 brick + float4 image + 64 KiB transfer function within 90 % of VRAM"}};
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < r.rows.size(); ++i) rows.push_back(plan_row_json(r.rows[i], i + 1, q.budget_ms.has_value()));
  nlohmann::json need = {{"volume_bytes", r.need.volume},
                         {"bricks_bytes", r.need.bricks},
                         {"image_bytes", r.need.image},
                         {"transfer_function_bytes", r.need.transfer_function},
                         {"total_bytes", r.need.total()}};
  return {{"request", request},
          {"basis", basis},
          {"memory_need", need},
          {"rows", rows},
          {"count", r.rows.size()},
          {"considered", r.considered},
          {"filtered_out", r.filtered_out},
          {"meets_any", q.budget_ms ? nlohmann::json(r.meets_any) : nlohmann::json(nullptr)},
          {"ranking_only", r.ranking_only},
          {"memory_only", r.memory_only},
          {"widest_interval_ratio", json_number(r.widest_span)},
          {"ranked", r.ranked},
          {"cheapest_meeting", r.cheapest_meeting ? nlohmann::json(r.cheapest_meeting->name) : nlohmann::json(nullptr)},
          {"likely_meeting", q.budget_ms ? nlohmann::json(r.likely_meeting) : nlohmann::json(nullptr)},
          {"surely_meeting", q.budget_ms ? nlohmann::json(r.surely_meeting) : nlohmann::json(nullptr)},
          {"cheapest_likely", r.cheapest_likely ? nlohmann::json(r.cheapest_likely->name) : nlohmann::json(nullptr)},
          {"message", r.message},
          {"warnings", r.warnings}};
}

namespace {

// No time model reaches the request: which devices hold the volume, and why there is no time.
void print_memory_plan(const plan::PlanResult& r) {
  const auto& q = r.request;
  const std::string size = plan::format_size(q.shape.file_bytes);
  std::printf("plan: %s%s at %dx%d\n", q.label.c_str(),
              q.label.find(size) == std::string::npos ? (" (" + size + ")").c_str() : "", q.width, q.height);
  std::printf("basis: memory only, no time model reaches this volume (below)\n");
  std::printf("memory: %s needed (volume %s, image %s, bricks and transfer function %s) within 90 %% of VRAM\n\n",
              plan::format_size(r.need.total()).c_str(), plan::format_size(r.need.volume).c_str(),
              plan::format_size(r.need.image).c_str(), plan::format_size(r.need.bricks + r.need.transfer_function).c_str());
  Table t({"#", "device", "source", "VRAM GB", "fits", "USD", "notes"});
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& row = r.rows[i];
    const std::string source = row.source == "measured" ? "measured " + row.device_type : "catalog";
    t.add({std::to_string(i + 1), row.name, source, std::isfinite(row.vram_gb) ? format_fixed(row.vram_gb, 0) : "-",
           row.memory.fits ? "yes" : "NO", row.price_usd ? format_fixed(*row.price_usd, 0) : "-",
           row.memory.single_alloc ? "" : "volume > 1 allocation"});
  }
  if (!t.empty()) t.print();
  std::printf("\n%s\n", r.message.c_str());
}

}  // namespace

void print_plan(const plan::PlanResult& r) {
  if (r.memory_only) return print_memory_plan(r);
  const auto& q = r.request;
  const std::string size = plan::format_size(q.shape.file_bytes);
  std::printf("plan: %s%s at %dx%d", q.label.c_str(),
              q.label.find(size) == std::string::npos ? (" (" + size + ")").c_str() : "", q.width, q.height);
  if (q.budget_ms) std::printf(", target %s", q.fps ? (format_fixed(*q.fps, 1) + " fps = " + ms(*q.budget_ms) + " ms").c_str()
                                                     : (ms(*q.budget_ms) + " ms per frame").c_str());
  const std::string method = r.basis.method == "model"                 ? "model " + r.basis.model
                             : r.basis.method == "cpu-to-gpu-transfer" ? "CPU-to-GPU transfer by " + r.basis.model
                                                                       : std::string("bandwidth scaling");
  std::printf("\nbasis: %s, %s\n", method.c_str(), r.basis.note.c_str());
  std::printf("volume step: %s (%s: %s)\n", r.basis.volume_step.c_str(), r.basis.volume_basis.c_str(),
              r.basis.volume_basis_note.c_str());
  for (const auto& e : r.basis.errors)
    std::printf("errors: %s (median %s, coverage of its 80 %% intervals %s)\n", e.description.c_str(),
                percent_cell(e.median_rel_error).c_str(), std::isfinite(e.coverage_80) ? format_fixed(e.coverage_80, 2).c_str() : "-");
  std::printf("memory: %s needed (volume %s, image %s, bricks and transfer function %s) within 90 %% of VRAM\n\n",
              plan::format_size(r.need.total()).c_str(), plan::format_size(r.need.volume).c_str(),
              plan::format_size(r.need.image).c_str(), plan::format_size(r.need.bricks + r.need.transfer_function).c_str());

  const std::string band = format_fixed(100 * q.coverage, 0) + " % interval";
  Table t({"#", "device", "source", "ms", band, "fps", "meets", "conf.", "VRAM GB", "fits", "USD", "fps/$", "notes"});
  std::size_t extrapolated = 0;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& row = r.rows[i];
    const bool interval = std::isfinite(row.low_ms);
    std::string notes = row.extrapolation.empty() ? "" : "extrapolated";
    if (!row.memory.single_alloc) notes += std::string(notes.empty() ? "" : ", ") + "volume > 1 allocation";
    extrapolated += !row.extrapolation.empty();
    const std::string source = row.source == "measured" ? "measured " + row.device_type : "catalog";
    t.add({std::to_string(i + 1), row.name, source, ms(row.predicted_ms),
           interval ? ms(row.low_ms) + " - " + ms(row.high_ms) : row.interval_basis == "measured" ? "measured" : "n/v",
           format_fixed(1000.0 / row.predicted_ms, 1), q.budget_ms ? (row.meets_target ? "yes" : "no") : "-",
           percent_cell(row.confidence), std::isfinite(row.vram_gb) ? format_fixed(row.vram_gb, 0) : "-",
           row.memory.fits ? "yes" : "NO", row.price_usd ? format_fixed(*row.price_usd, 0) : "-",
           std::isfinite(row.fps_per_dollar) ? format_fixed(row.fps_per_dollar, 3) : "-", notes});
  }
  if (!t.empty()) t.print();
  std::printf("\n%s\n", r.message.c_str());
  if (!r.basis.validated)
    std::printf("%s: treat these times as estimates until three or more GPUs are collected (n/v: no interval).\n",
                r.basis.note.c_str());
  if (extrapolated)
    std::printf("%zu row(s) extrapolated beyond the measured data (reasons in --json, 'extrapolation'); e.g. %s\n",
                extrapolated, [&] {
                  for (const auto& row : r.rows)
                    if (!row.extrapolation.empty()) return row.name + ": " + row.extrapolation.front();
                  return std::string();
                }().c_str());
}

}  // namespace volperf::cli
