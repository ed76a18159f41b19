#include "report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace volperf::report::svg {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string tick_label(double v) {
  char buf[32];
  if (v != 0 && (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-3))
    std::snprintf(buf, sizeof buf, "%.0e", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string fixed_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : "%.3g", v);
  return buf;
}

// A data range mapped onto a pixel range, linear or logarithmic, with readable tick positions.
struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  double from = 0, to = 1;  // pixels of lo and hi

  double map(double v) const {
    const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
    return from + t * (to - from);
  }
  std::vector<double> ticks() const {
    std::vector<double> out;
    if (log) {
      for (int e = int(std::floor(std::log10(lo))); e <= int(std::ceil(std::log10(hi))); ++e)
        for (double m : {1.0, 2.0, 5.0}) {
          const double v = m * std::pow(10.0, e);
          const bool decades_only = std::log10(hi / lo) > 3;
          if (v >= lo * 0.999 && v <= hi * 1.001 && (m == 1.0 || !decades_only)) out.push_back(v);
        }
      return out;
    }
    const double raw = (hi - lo) / 5, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    double step = magnitude;
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * magnitude >= raw) {
        step = m * magnitude;
        break;
      }
    for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push_back(std::fabs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
};

Axis axis_for(std::vector<double> values, bool log, bool from_zero, double from, double to) {
  values.erase(std::remove_if(values.begin(), values.end(),
                              [&](double v) { return !std::isfinite(v) || (log && v <= 0); }),
               values.end());
  Axis a;
  a.log = log;
  a.from = from;
  a.to = to;
  if (values.empty()) return a.lo = log ? 1 : 0, a.hi = log ? 10 : 1, a;
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  if (log) {
    a.lo = std::pow(10.0, std::floor(std::log10(*mn)));
    a.hi = std::pow(10.0, std::ceil(std::log10(*mx)));
    if (a.hi <= a.lo) a.hi = a.lo * 10;
  } else {
    a.lo = from_zero ? std::min(0.0, *mn) : *mn;
    a.hi = *mx > a.lo ? *mx * 1.05 : a.lo + 1;
  }
  return a;
}

std::string color_of(const std::string& given, std::size_t i) {
  return given.empty() ? palette()[i % palette().size()] : given;
}

void header(std::ostringstream& s, int width, int height, const std::string& title) {
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\">"
    << "<title>" << escape(title) << "</title>"
    << "<text x=\"" << width / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">"
    << escape(title) << "</text>";
}

template <class Labelled>
void legend(std::ostringstream& s, const std::vector<Labelled>& series, double x, double y) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double ly = y + 16.0 * double(i);
    s << "<rect x=\"" << num(x) << "\" y=\"" << num(ly - 9) << "\" width=\"10\" height=\"10\" fill=\""
      << color_of(series[i].color, i) << "\"/><text x=\"" << num(x + 14) << "\" y=\"" << num(ly) << "\">"
      << escape(series[i].label) << "</text>";
  }
}

void y_axis(std::ostringstream& s, const Axis& a, double left, double right, const std::string& label, double mid) {
  for (double t : a.ticks()) {
    const double y = a.map(t);
    s << "<line x1=\"" << num(left) << "\" x2=\"" << num(right) << "\" y1=\"" << num(y) << "\" y2=\"" << num(y)
      << "\" stroke=\"#ddd\"/><text x=\"" << num(left - 4) << "\" y=\"" << num(y + 4) << "\" text-anchor=\"end\">"
      << tick_label(t) << "</text>";
  }
  s << "<text transform=\"translate(14," << num(mid) << ") rotate(-90)\" text-anchor=\"middle\">" << escape(label)
    << "</text>";
}

}  // namespace

const std::vector<std::string>& palette() {
  static const std::vector<std::string> colors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                  "#E69F00", "#56B4E9", "#F0E442", "#000000"};
  return colors;
}

std::string escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string render(const BarChart& c) {
  std::ostringstream s;
  // Category labels run at 45 degrees below the plot: leave room for the longest one.
  std::size_t longest = 0;
  for (const auto& cat : c.categories) longest = std::max(longest, cat.size());
  const double label_room = 24 + 4.6 * double(longest);
  const int height = std::max(c.height + int(label_room), 54 + 16 * int(c.series.size()));
  // The legend sits right of the plot: as wide as its longest label (about 6.2 px per character at 11 px).
  std::size_t longest_label = 0;
  for (const auto& series : c.series) longest_label = std::max(longest_label, series.label.size());
  const double legend_room = std::max(150.0, 30 + 6.2 * double(longest_label));
  const int width = c.width + int(std::max(0.0, legend_room - 150.0));
  header(s, width, height, c.title);
  const double left = 64, right = width - legend_room, top = 34, bottom = c.height;
  std::vector<double> all;
  for (const auto& series : c.series)
    for (double v : series.values) all.push_back(c.y_max > 0 ? std::min(v, c.y_max) : v);
  const Axis y = axis_for(all, c.log_y, true, bottom, top);
  y_axis(s, y, left, right, c.y_label, (top + bottom) / 2);
  const double group = (right - left) / double(std::max<std::size_t>(1, c.categories.size()));
  const double bar = group * 0.8 / double(std::max<std::size_t>(1, c.series.size()));
  const double base = y.log ? bottom : y.map(0);
  for (std::size_t k = 0; k < c.categories.size(); ++k) {
    const double gx = left + group * double(k);
    for (std::size_t i = 0; i < c.series.size(); ++i) {
      const double v = k < c.series[i].values.size() ? c.series[i].values[k] : std::nan("");
      if (!std::isfinite(v) || (y.log && v <= 0)) continue;
      const bool clipped = c.y_max > 0 && v > c.y_max;
      const double top_px = y.map(clipped ? c.y_max : v), x = gx + group * 0.1 + bar * double(i);
      s << "<rect x=\"" << num(x) << "\" y=\"" << num(std::min(top_px, base)) << "\" width=\"" << num(bar * 0.95)
        << "\" height=\"" << num(std::fabs(base - top_px)) << "\" fill=\"" << color_of(c.series[i].color, i)
        << "\"><title>" << escape(c.series[i].label + " / " + c.categories[k] + ": " + tick_label(v)) << "</title></rect>";
      if (clipped)  // the true value, written down the clipped bar
        s << "<text transform=\"translate(" << num(x + bar * 0.6) << "," << num(top_px + 4)
          << ") rotate(90)\" font-size=\"9\" fill=\"#fff\">" << fixed_label(v) << "</text>";
    }
    s << "<text transform=\"translate(" << num(gx + group / 2) << "," << num(bottom + 8)
      << ") rotate(45)\" text-anchor=\"start\">" << escape(c.categories[k]) << "</text>";
  }
  s << "<line x1=\"" << num(left) << "\" x2=\"" << num(right) << "\" y1=\"" << num(base) << "\" y2=\"" << num(base)
    << "\" stroke=\"#333\"/>";
  legend(s, c.series, right + 12, top + 10);
  s << "</svg>";
  return s.str();
}

std::string render(const Scatter& c) {
  std::ostringstream s;
  header(s, c.width, c.height, c.title);
  const double left = 70, right = c.width - 20.0, top = 34, bottom = c.height - 60.0 - 16.0 * double(c.series.size());
  std::vector<double> xs, ys;
  for (const auto& series : c.series)
    for (const auto& p : series.points) xs.push_back(p.x), ys.push_back(p.y);
  if (c.diagonal) {  // one range for both axes, so y = x is the diagonal
    xs.insert(xs.end(), ys.begin(), ys.end());
    ys = xs;
  }
  const Axis x = axis_for(xs, c.log_x, false, left, right), y = axis_for(ys, c.log_y, false, bottom, top);
  y_axis(s, y, left, right, c.y_label, (top + bottom) / 2);
  for (double t : x.ticks()) {
    const double px = x.map(t);
    s << "<line x1=\"" << num(px) << "\" x2=\"" << num(px) << "\" y1=\"" << num(top) << "\" y2=\"" << num(bottom)
      << "\" stroke=\"#eee\"/><text x=\"" << num(px) << "\" y=\"" << num(bottom + 14) << "\" text-anchor=\"middle\">"
      << tick_label(t) << "</text>";
  }
  s << "<text x=\"" << num((left + right) / 2) << "\" y=\"" << num(bottom + 32) << "\" text-anchor=\"middle\">"
    << escape(c.x_label) << "</text>";
  s << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(right - left) << "\" height=\""
    << num(bottom - top) << "\" fill=\"none\" stroke=\"#333\"/>";
  if (c.diagonal)
    s << "<line x1=\"" << num(x.map(x.lo)) << "\" y1=\"" << num(y.map(x.lo)) << "\" x2=\"" << num(x.map(x.hi))
      << "\" y2=\"" << num(y.map(x.hi)) << "\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>";
  for (std::size_t i = 0; i < c.series.size(); ++i)
    for (const auto& p : c.series[i].points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || (c.log_x && p.x <= 0) || (c.log_y && p.y <= 0)) continue;
      s << "<circle cx=\"" << num(x.map(p.x)) << "\" cy=\"" << num(y.map(p.y)) << "\" r=\"2.5\" fill=\""
        << color_of(c.series[i].color, i) << "\" fill-opacity=\"0.6\"><title>" << escape(p.tooltip) << "</title></circle>";
    }
  legend(s, c.series, left, bottom + 52);
  s << "</svg>";
  return s.str();
}

}  // namespace volperf::report::svg
