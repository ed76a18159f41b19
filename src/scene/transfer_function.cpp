#include "scene/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "core/csv.hpp"
#include "core/error.hpp"

namespace volperf::scene {
namespace {

struct Knot {
  double value;
  double v[3];
};
struct AlphaKnot {
  double value, a;
};

// Piecewise-linear interpolation of a sorted knot list; constant beyond the ends.
template <class K, class Get>
double interpolate(const std::vector<K>& knots, double x, Get get) {
  if (x <= knots.front().value) return get(knots.front());
  if (x >= knots.back().value) return get(knots.back());
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const K& p = knots[i];
    const K& q = knots[i + 1];
    if (x < q.value) {
      if (q.value <= p.value) return get(q);
      const double f = (x - p.value) / (q.value - p.value);
      return get(p) + f * (get(q) - get(p));
    }
  }
  return get(knots.back());
}

// Colour and opacity are specified separately (as in VTK); both are piecewise linear, so sampling both
// at the union of their knots gives one RGBA list that is exactly the same function.
TransferFunction merge(const std::string& name, const std::vector<AlphaKnot>& alpha, const std::vector<Knot>& colour) {
  std::set<double> values;
  for (const auto& k : alpha) values.insert(k.value);
  for (const auto& k : colour) values.insert(k.value);
  std::vector<ControlPoint> points;
  for (double x : values) {
    points.push_back({x, interpolate(colour, x, [](const Knot& k) { return k.v[0]; }),
                      interpolate(colour, x, [](const Knot& k) { return k.v[1]; }),
                      interpolate(colour, x, [](const Knot& k) { return k.v[2]; }),
                      interpolate(alpha, x, [](const AlphaKnot& k) { return k.a; })});
  }
  return TransferFunction(name, points);
}

std::string check_points(const std::vector<ControlPoint>& points) {
  if (points.size() < 2) return "needs at least 2 control points, found " + std::to_string(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const std::string where = "control point " + std::to_string(i + 1);
    for (double c : {p.value, p.r, p.g, p.b, p.a})
      if (!std::isfinite(c) || c < 0 || c > 1) return where + ": every field must be a number in 0..1";
    if (i > 0 && p.value < points[i - 1].value) return where + ": values must not decrease";
  }
  return "";
}

}  // namespace

TransferFunction::TransferFunction(std::string name, std::vector<ControlPoint> points)
    : name_(std::move(name)), points_(std::move(points)) {
  // Only the count is checked here: files and JSON are validated in full before they get here, and the
  // invalid-frame tests need to build a function with a NaN directly.
  if (points_.size() < 2) throw std::invalid_argument(check_points(points_));
}

Rgba TransferFunction::evaluate(double x) const {
  const auto& k = points_;
  return {interpolate(k, x, [](const ControlPoint& p) { return p.r; }),
          interpolate(k, x, [](const ControlPoint& p) { return p.g; }),
          interpolate(k, x, [](const ControlPoint& p) { return p.b; }),
          interpolate(k, x, [](const ControlPoint& p) { return p.a; })};
}

double TransferFunction::average_alpha() const {
  // Trapezoids between knots plus the constant ends.
  double sum = points_.front().a * points_.front().value + points_.back().a * (1.0 - points_.back().value);
  for (std::size_t i = 0; i + 1 < points_.size(); ++i)
    sum += 0.5 * (points_[i].a + points_[i + 1].a) * (points_[i + 1].value - points_[i].value);
  return sum;
}

std::vector<float> TransferFunction::kernel_table(int size, double step) const {
  std::vector<float> table(std::size_t(size) * 4);
  for (int i = 0; i < size; ++i) {
    const Rgba c = evaluate(double(i) / (size - 1));
    const double a = 1.0 - std::pow(1.0 - std::min(c.a, 1.0), step);
    table[4 * i + 0] = float(c.r * a);
    table[4 * i + 1] = float(c.g * a);
    table[4 * i + 2] = float(c.b * a);
    table[4 * i + 3] = float(a);
  }
  return table;
}

nlohmann::json TransferFunction::to_json() const {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : points_) points.push_back({p.value, p.r, p.g, p.b, p.a});
  return {{"name", name_}, {"points", points}};
}

TransferFunction TransferFunction::from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array())
    throw std::invalid_argument("transfer function must be an object with a \"points\" array");
  std::vector<ControlPoint> points;
  for (const auto& row : j["points"]) {
    if (!row.is_array() || row.size() != 5)
      throw std::invalid_argument("each transfer-function point must be [value, r, g, b, a]");
    for (const auto& x : row)
      if (!x.is_number()) throw std::invalid_argument("transfer-function point fields must be numbers");
    points.push_back({row[0].get<double>(), row[1].get<double>(), row[2].get<double>(), row[3].get<double>(),
                      row[4].get<double>()});
  }
  if (auto problem = check_points(points); !problem.empty()) throw std::invalid_argument(problem);
  return TransferFunction(j.value("name", std::string("custom")), points);
}

std::vector<std::string> preset_names() { return {"ramp", "bone", "soft", "highlight", "opaque"}; }

bool is_preset(const std::string& name) {
  const auto names = preset_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

TransferFunction preset(const std::string& name) {
  // ramp: the comparison setting of the ray-caster issue (the same as the VTK reference script).
  if (name == "ramp")
    return merge(name, {{0, 0}, {0.25, 0}, {0.6, 0.2}, {1, 0.8}},
                 {{0, {0, 0, 0}}, {0.5, {1, 0.5, 0.3}}, {1, {1, 1, 0.9}}});
  // bone: dense material only, nearly opaque, ivory.
  if (name == "bone")
    return merge(name, {{0, 0}, {0.4, 0}, {0.5, 0.7}, {1, 0.95}},
                 {{0, {0.6, 0.35, 0.25}}, {0.5, {0.95, 0.88, 0.75}}, {1, {1, 1, 1}}});
  // soft: everything above a low floor, faint: long rays, little early termination.
  if (name == "soft")
    return merge(name, {{0, 0}, {0.08, 0}, {1, 0.12}}, {{0, {0.1, 0.25, 0.7}}, {1, {0.9, 0.95, 1}}});
  // highlight: a narrow band of values, everything else transparent.
  if (name == "highlight")
    return merge(name, {{0, 0}, {0.42, 0}, {0.5, 0.9}, {0.58, 0}, {1, 0}},
                 {{0, {1, 0.2, 0.1}}, {1, {1, 0.9, 0.2}}});
  // opaque: a hard step at half the range, white; geometry checks use it.
  if (name == "opaque") return TransferFunction(name, {{0, 1, 1, 1, 0}, {0.5, 1, 1, 1, 0}, {0.5, 1, 1, 1, 1}, {1, 1, 1, 1, 1}});
  throw std::invalid_argument("unknown transfer-function preset '" + name + "'");
}

TransferFunction load_transfer_function(const std::string& path) {
  csv::Dialect dialect;
  dialect.comments = true;
  dialect.default_header = {"value", "r", "g", "b", "a"};
  const auto table = csv::Table::read(path, dialect);
  if (table.header().size() != 5)
    fail_input(path, table.header_line(),
               "expected the 5 columns value,r,g,b,a, the header has " + std::to_string(table.header().size()));
  std::vector<ControlPoint> points;
  for (const auto& row : table.rows()) {
    double f[5];
    for (std::size_t i = 0; i < 5; ++i) {
      f[i] = table.number(row, i);
      if (f[i] < 0 || f[i] > 1) table.fail(row, i, "'" + row.cells[i] + "' is outside 0..1");
    }
    if (!points.empty() && f[0] < points.back().value)
      table.fail(row, 0,
                 "values must not decrease (" + row.cells[0] + " after " + std::to_string(points.back().value) + ")");
    points.push_back({f[0], f[1], f[2], f[3], f[4]});
  }
  if (points.size() < 2) fail_input(path, "a transfer function needs at least 2 control points, found " + std::to_string(points.size()));
  std::string stem = path.substr(path.find_last_of('/') + 1);
  return TransferFunction(stem, points);
}

TransferFunction resolve_transfer_function(const std::string& preset_or_file) {
  if (is_preset(preset_or_file)) return preset(preset_or_file);
  return load_transfer_function(preset_or_file);
}

}  // namespace volperf::scene
