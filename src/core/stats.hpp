#pragma once
// Robust summaries of repeated timings: the median is the reported value, MAD the spread, and a
// sample is flagged (never dropped) as an outlier when it lies more than k scaled MADs from the median.
#include <cstddef>
#include <utility>
#include <vector>

namespace volperf::stats {

struct Summary {
  std::size_t n = 0;
  double median = 0, min = 0, max = 0, mean = 0;
  double mad = 0;  // median absolute deviation, unscaled
  double cv = 0;   // standard deviation / mean
};

double median(std::vector<double> values);
// Linear interpolation between order statistics of sorted values (type 7, R's and NumPy's default);
// NaN for no values.
double quantile(const std::vector<double>& sorted, double q);
// The band [lower, upper] of sorted past errors that holds a new, exchangeable error with probability at
// least `coverage` (split conformal prediction; Lei, G'Sell, Rinaldo, Tibshirani and Wasserman 2018, JASA
// 113(523)): the floor((n + 1) t)-th and the ceil((n + 1) (1 - t))-th smallest, t = (1 - coverage) / 2.
// Interpolated quantiles at t and 1 - t cover less than asked when n is small (about 0.65 of the time for
// an 80 % band from 10 errors); these ranks never do. Where n is too small for them the extremes are
// returned (they cover (n - 1) / (n + 1)). NaNs for no values.
std::pair<double, double> conformal_band(const std::vector<double>& sorted, double coverage);
// The 0-based positions conformal_band reads in `count` sorted values (count > 0): values that are
// only partitioned at these two (nth_element) give the same band as a full sort.
std::pair<std::size_t, std::size_t> conformal_ranks(std::size_t count, double coverage);
// Partitions `values` in place at those two positions (no full sort), so that conformal_band(values,
// coverage) gives the band of the sorted values; nothing for no values.
void partition_for_conformal_band(std::vector<double>& values, double coverage);
double mad(const std::vector<double>& values, double median);
Summary summarize(const std::vector<double>& values);
// 1 - RSS / TSS of `predicted` against `measured` (TSS about the measured mean, two passes); NaN for no
// values or no spread. Every module's R^2 (models' training fit, held-out scores, frame prediction).
double r_squared(const std::vector<double>& measured, const std::vector<double>& predicted);
// Outlier flags: |x - median| > k * 1.4826 * MAD (1.4826 makes MAD estimate sigma for normal data).
std::vector<bool> outliers(const std::vector<double>& values, double k = 3.5);

}  // namespace volperf::stats
