#pragma once
// Self-contained SVG charts for the HTML reports: no scripts, no fonts or styles from the network.
// Every chart has a title, labelled axes with units, ticks and a legend, so a chart read on its own
// (or printed) still says what it shows. Reuse these for new plots instead of writing SVG by hand.
#include <string>
#include <string_view>
#include <vector>

namespace volperf::report::svg {

// Colour-blind-safe palette (Okabe-Ito); series take colours in order unless given one.
const std::vector<std::string>& palette();
std::string escape(std::string_view text);  // XML text and attribute escaping

struct Series {
  std::string label;
  std::vector<double> values;  // one per category; NaN leaves a gap
  std::string color;           // empty: from the palette
};

struct BarChart {
  std::string title, y_label;  // y_label carries the unit, e.g. "median relative error (%)"
  std::vector<std::string> categories;
  std::vector<Series> series;  // grouped bars, one group per category
  bool log_y = false;
  double y_max = 0;            // 0: from the data; values above are drawn clipped with a marker
  int width = 760, height = 320;  // height: bottom of the plot area; category labels are added below
};
std::string render(const BarChart& chart);

struct Point {
  double x = 0, y = 0;
  std::string tooltip;  // shown by the browser on hover (<title>)
};

struct ScatterSeries {
  std::string label;
  std::vector<Point> points;
  std::string color;
};

struct Scatter {
  std::string title, x_label, y_label;
  std::vector<ScatterSeries> series;
  bool log_x = false, log_y = false;
  bool diagonal = false;  // y = x reference line (measured vs predicted)
  int width = 560, height = 480;
};
std::string render(const Scatter& chart);

}  // namespace volperf::report::svg
