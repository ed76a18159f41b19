// The answer of plan --workload for people (a table), for programs (JSON) and for a browser (one page with
// its chart inline).
#include "cli/plan_workload.hpp"

#include <cmath>
#include <cstdio>

#include "cli/plan_output.hpp"
#include "core/json_number.hpp"
#include "report/svg.hpp"

namespace volperf::cli {
namespace {

std::string frame_text(double v) { return std::isfinite(v) ? format_fixed(v, v >= 100 ? 0 : v >= 1 ? 1 : 3) : "-"; }
std::string usd_text(double v) { return std::isfinite(v) ? "$" + format_fixed(v, 0) : "-"; }

nlohmann::json fleet_json(const plan::Fleet& f) {
  nlohmann::json sessions = nlohmann::json::array(), gpus = nlohmann::json::array();
  for (const auto& s : f.sessions)
    sessions.push_back({{"name", s.name},
                        {"users", s.users},
                        {"gpus", s.gpus},
                        {"group", s.group},
                        {"predicted_ms", json_number(s.predicted_ms)},
                        {"interval", {json_number(s.low_ms), json_number(s.high_ms)}},
                        {"confidence_alone", json_number(s.confidence)},
                        {"p_meets", json_number(s.p_meets)}});
  for (const auto& g : f.gpus) {
    nlohmann::json users = nlohmann::json::array();
    for (const auto& [name, n] : g.users) users.push_back({{"session", name}, {"users", n}});
    gpus.push_back({{"group", g.group},
                    {"users", users},
                    {"utilisation", g.utilisation},
                    {"memory_bytes", g.memory_bytes},
                    {"usable_bytes", g.usable_bytes}});
  }
  return {{"gpu", f.gpu},
          {"vendor", f.vendor},
          {"count", f.count},
          {"nodes", f.nodes},
          {"lower_bound", f.lower_bound},
          {"exact", f.exact},
          {"unit_price_usd", json_number(f.unit_price)},
          {"price_usd", json_number(f.price_usd)},
          {"price_source", f.price_source},
          {"p_meets_all", json_number(f.p_meets_all)},
          {"p_method", f.p_method},
          {"sizing", f.sizing},
          {"sessions", sessions},
          {"assignment", gpus}};
}

}  // namespace

nlohmann::json workload_json(const plan::WorkloadResult& r) {
  const auto& w = r.workload;
  nlohmann::json sessions = nlohmann::json::array(), fleets = nlohmann::json::array(), picks = nlohmann::json::array();
  for (std::size_t i = 0; i < w.sessions.size(); ++i) {
    const auto& s = w.sessions[i];
    const auto& p = r.plans[i];
    sessions.push_back({{"name", s.name},
                        {"volume", s.volume.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.volume)},
                        {"file_bytes", p.request.shape.file_bytes},
                        {"image", {s.width, s.height}},
                        {"fps", s.fps},
                        {"users", s.users},
                        {"basis", {{"method", p.basis.method}, {"model", p.basis.model}, {"note", p.basis.note},
                                   {"volume_basis", p.basis.volume_basis}, {"extrapolation_note", p.basis.extrapolation_note}}},
                        {"plan_message", p.message}});
  }
  for (const auto& f : r.fleets) fleets.push_back(fleet_json(f));
  for (const auto& p : r.picks)
    picks.push_back({{"level", p.level}, {"fleet", p.fleet >= 0 ? nlohmann::json(p.fleet) : nlohmann::json(nullptr)}});
  return {{"workload", {{"file", w.file},
                        {"gpus_per_node", w.gpus_per_node},
                        {"headroom", w.headroom},
                        {"budget_usd", w.budget_usd ? nlohmann::json(*w.budget_usd) : nlohmann::json(nullptr)},
                        {"vendor", w.vendor ? nlohmann::json(*w.vendor) : nlohmann::json(nullptr)}}},
          {"sessions", sessions},
          {"fleets", fleets},
          {"pareto", r.pareto},
          {"picks", picks},
          {"gpu_kinds", r.kinds},
          {"gpu_kinds_serving", r.kinds_served},
          {"fleets_over_budget", r.over_budget},
          {"without_price", r.without_price},
          {"unserved_examples", r.unserved},
          {"method", {{"packing", "per GPU kind: the least count by dynamic programming over users per session when "
                                  "the states are few (exact), else first fit decreasing (lower_bound beside it)"},
                      {"probability", "GPU-step error shared by every session on a GPU kind, volume-step error one per "
                                      "volume, independent between volumes (docs/procurement.md)"}}},
          {"optimise_seconds", r.optimise_seconds},
          {"message", r.message},
          {"warnings", r.warnings}};
}

void print_workload(const plan::WorkloadResult& r) {
  const auto& w = r.workload;
  std::printf("plan --workload %s: %zu session(s), headroom %s, %d GPUs per node%s\n", w.file.c_str(), w.sessions.size(),
              percent_cell(w.headroom).c_str(), w.gpus_per_node,
              w.budget_usd ? (", budget " + usd_text(*w.budget_usd)).c_str() : "");
  for (std::size_t i = 0; i < w.sessions.size(); ++i) {
    const auto& s = w.sessions[i];
    std::printf("  %-12s %d user(s) at %s fps, %dx%d, %s: %s\n", s.name.c_str(), s.users, format_fixed(s.fps, 3).c_str(),
                s.width, s.height, r.plans[i].request.label.c_str(), r.plans[i].basis.note.c_str());
  }
  const auto print_rows = [&](const char* title, const std::vector<int>& which) {
    std::printf("\n%s\n#   GPUs  GPU                              nodes  price         P(all)  sizing     per session: GPUs, ms, P\n", title);
    for (int i : which) {
      const auto& f = r.fleets[std::size_t(i)];
      std::string per;
      for (const auto& s : f.sessions)
        per += (per.empty() ? "" : "; ") + s.name + " " + std::to_string(s.gpus) + ", " + frame_text(s.predicted_ms) + ", " + percent_cell(s.p_meets);
      std::printf("%-3d %-5d %-32s %-6d %-13s %-7s %-10s %s\n", i + 1, f.count, f.gpu.c_str(), f.nodes, usd_text(f.price_usd).c_str(),
                  percent_cell(f.p_meets_all).c_str(), f.sizing.c_str(), per.c_str());
    }
  };
  if (!r.pareto.empty()) print_rows("Pareto set: cheapest first, each more likely to serve every session than all cheaper ones", r.pareto);
  std::vector<int> cheapest;
  for (std::size_t i = 0; i < r.fleets.size() && i < 10; ++i) cheapest.push_back(int(i));
  if (!cheapest.empty()) print_rows("The cheapest fleets (every fleet in --json)", cheapest);
  if (!r.without_price.empty())
    std::printf("\n%zu GPU kind(s) could serve the mix but have no price (give them with --prices FILE), e.g. %s\n",
                r.without_price.size(), r.without_price.front().c_str());
  std::printf("\n%s\n", r.message.c_str());
}

std::string workload_html(const plan::WorkloadResult& r) {
  using report::svg::escape;
  report::svg::Scatter chart;
  chart.title = "Fleets: price against the probability that every session meets its rate";
  chart.x_label = "fleet price (US dollars)";
  chart.y_label = "P(every session meets its rate) (%)";
  chart.log_x = true;
  report::svg::ScatterSeries all{"fleet (GPU kind x count)", {}, ""}, front{"Pareto set", {}, ""};
  for (std::size_t i = 0; i < r.fleets.size(); ++i) {
    const auto& f = r.fleets[i];
    if (!std::isfinite(f.p_meets_all) || !(f.price_usd > 0)) continue;
    report::svg::Point p{f.price_usd, 100 * f.p_meets_all,
                         std::to_string(f.count) + " x " + f.gpu + ": " + usd_text(f.price_usd) + ", " + percent_cell(f.p_meets_all)};
    bool pareto = false;
    for (int k : r.pareto) pareto = pareto || k == int(i);
    (pareto ? front : all).points.push_back(p);
  }
  chart.series = {all, front};
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>volperf plan --workload</title>\n"
                  "<style>body{font-family:sans-serif;margin:2em;max-width:72em}table{border-collapse:collapse}"
                  "td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}.warn{color:#a33}</style></head><body>\n";
  h += "<h1>Workload plan</h1>\n<p id=\"answer\"><strong>" + escape(r.message) + "</strong></p>\n";
  h += "<h2>Sessions</h2>\n<table id=\"sessions\"><tr><th>session</th><th>users</th><th>fps</th><th>image</th><th>volume</th>"
       "<th>basis</th></tr>\n";
  for (std::size_t i = 0; i < r.workload.sessions.size(); ++i) {
    const auto& s = r.workload.sessions[i];
    h += "<tr><td>" + escape(s.name) + "</td><td>" + std::to_string(s.users) + "</td><td>" + format_fixed(s.fps, 3) +
         "</td><td>" + std::to_string(s.width) + "x" + std::to_string(s.height) + "</td><td>" +
         escape(r.plans[i].request.label) + "</td><td>" + escape(r.plans[i].basis.note) + "</td></tr>\n";
  }
  h += "</table>\n<h2>Price against probability</h2>\n<figure id=\"chart\">" + report::svg::render(chart) + "</figure>\n";
  h += "<h2>Fleets, cheapest first</h2>\n<table id=\"fleets\"><tr><th>#</th><th>GPUs</th><th>GPU</th><th>nodes</th>"
       "<th>price</th><th>P(all meet)</th><th>method</th><th>sizing</th><th>per session: GPUs, predicted ms "
       "[80 % interval], P</th></tr>\n";
  for (std::size_t i = 0; i < r.fleets.size(); ++i) {
    const auto& f = r.fleets[i];
    std::string per;
    for (const auto& s : f.sessions)
      per += escape(s.name) + ": " + std::to_string(s.gpus) + ", " + frame_text(s.predicted_ms) + " [" + frame_text(s.low_ms) + " - " +
             frame_text(s.high_ms) + "], " + percent_cell(s.p_meets) + "<br>";
    h += "<tr><td>" + std::to_string(i + 1) + "</td><td>" + std::to_string(f.count) + "</td><td>" + escape(f.gpu) +
         "</td><td>" + std::to_string(f.nodes) + "</td><td>" + usd_text(f.price_usd) + "</td><td>" + percent_cell(f.p_meets_all) +
         "</td><td>" + escape(f.p_method) + "</td><td>" + escape(f.sizing) + "</td><td>" + per + "</td></tr>\n";
  }
  h += "</table>\n<h2>How this was computed</h2>\n<p>Each session is planned as <code>volperf plan</code> plans one "
       "volume. Per GPU kind the users are packed onto the fewest GPUs that keep every GPU within the headroom at frame "
       "times sized at their prediction or an error quantile; the probability treats the GPU step's held-out error as "
       "shared by every session on a kind and the volume step's as independent between volumes "
       "(docs/procurement.md).</p>\n";
  if (!r.without_price.empty()) {
    h += "<p>Left out for lack of a price (" + std::to_string(r.without_price.size()) + "): ";
    for (std::size_t i = 0; i < r.without_price.size(); ++i) h += (i ? ", " : "") + escape(r.without_price[i]);
    h += "</p>\n";
  }
  if (!r.warnings.empty()) {
    h += "<h2>Warnings</h2>\n<ul>\n";
    for (const auto& w : r.warnings) h += "<li class=\"warn\">" + escape(w) + "</li>\n";
    h += "</ul>\n";
  }
  return h + "</body></html>\n";
}

}  // namespace volperf::cli
