#include "core/stats.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace volperf::stats {

namespace {

// Doubles as unsigned integers of the same order (negatives flipped whole, positives by their sign
// bit), so the k-th smallest can be found by its digits, most significant first.
std::uint64_t order_key(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u >> 63 ? ~u : u | (std::uint64_t(1) << 63);
}

double from_order_key(std::uint64_t k) {
  const std::uint64_t u = k >> 63 ? k & ~(std::uint64_t(1) << 63) : ~k;
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// The median of many values by a most-significant-digit radix select on their order keys: a few
// linear passes (a histogram of 11 bits, then only the values of the bucket that holds the middle
// rank) instead of nth_element's data-dependent branches, which the cross-validations' thousands of
// medians of thousands of errors spent most of their time mispredicting. The same order statistics,
// so the same value. False (nothing computed) when a value is NaN, which has no rank, or -0, which
// ranks with +0 but has a key of its own.
bool radix_median(const std::vector<double>& v, double& median) {
  constexpr int bits = 11;
  constexpr std::uint64_t mask = (std::uint64_t(1) << bits) - 1, negative_zero = ~(std::uint64_t(1) << 63);
  thread_local std::vector<std::uint64_t> keys, bucket;
  const std::size_t n = v.size(), mid = n / 2;
  keys.resize(n);
  std::uint32_t count[1u << bits] = {};
  bool unranked = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t key = order_key(v[i]);
    keys[i] = key;
    unranked |= std::isnan(v[i]) | (key == negative_zero);
    ++count[key >> (64 - bits)];
  }
  if (unranked) return false;
  const std::vector<std::uint64_t>* from = &keys;
  std::size_t k = mid;
  for (int shift = 64 - bits;; shift = std::max(shift - bits, 0)) {
    if (shift != 64 - bits) {
      std::fill(std::begin(count), std::end(count), 0u);
      for (std::uint64_t key : *from) ++count[(key >> shift) & mask];
    }
    std::uint64_t digit = 0;
    for (; k >= count[digit]; ++digit) k -= count[digit];
    thread_local std::vector<std::uint64_t> next;
    next.resize(count[digit] + 1);  // each key is written, then kept (the cursor moves) or overwritten
    std::size_t m = 0;
    for (std::uint64_t key : *from) {  // the bucket's keys, without branches
      next[m] = key;
      m += ((key >> shift) & mask) == digit;
    }
    next.resize(m);
    bucket.swap(next);
    from = &bucket;
    if (bucket.size() <= 32 || shift == 0) break;  // shift 0: every digit fixed, all keys equal
  }
  std::nth_element(bucket.begin(), bucket.begin() + std::ptrdiff_t(k), bucket.end());
  const std::uint64_t upper = bucket[k];
  median = from_order_key(upper);
  if (n % 2) return true;
  // The lower middle value: the largest below the upper one if the upper one has rank mid exactly,
  // else (a tie across the middle) the upper one itself.
  std::size_t below = 0;
  std::uint64_t lower = 0;
  for (std::uint64_t key : keys) {
    below += key < upper;
    const std::uint64_t candidate = key < upper ? key : 0;
    lower = candidate > lower ? candidate : lower;
  }
  median = 0.5 * ((below == mid ? from_order_key(lower) : median) + median);
  return true;
}

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median of no values");
  double fast;
  if (v.size() >= 256 && radix_median(v, fast)) return fast;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2) return v[mid];
  const double upper = v[mid];
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (lower + upper);
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = q * double(sorted.size() - 1);
  const std::size_t lo = std::size_t(std::floor(h)), hi = std::min(sorted.size() - 1, lo + 1);
  return sorted[lo] + (h - double(lo)) * (sorted[hi] - sorted[lo]);
}

std::pair<std::size_t, std::size_t> conformal_ranks(std::size_t count, double coverage) {
  const double n = double(count), tail = (1 - coverage) / 2;
  // 1-based ranks; the small epsilon keeps (n + 1) t = 2 from landing at 1.9999... by rounding.
  const double k = std::floor((n + 1) * tail + 1e-9), m = std::ceil((n + 1) * (1 - tail) - 1e-9);
  return {std::size_t(std::clamp(k, 1.0, n)) - 1, std::size_t(std::clamp(m, 1.0, n)) - 1};
}

void partition_for_conformal_band(std::vector<double>& values, double coverage) {
  if (values.empty()) return;
  const auto [lo, hi] = conformal_ranks(values.size(), coverage);
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(hi), values.end());
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(lo), values.begin() + std::ptrdiff_t(hi));
}

std::pair<double, double> conformal_band(const std::vector<double>& sorted, double coverage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (sorted.empty()) return {nan, nan};
  const auto [lo, hi] = conformal_ranks(sorted.size(), coverage);
  return {sorted[lo], sorted[hi]};
}

double mad(const std::vector<double>& v, double med) {
  std::vector<double> dev(v.size());
  std::transform(v.begin(), v.end(), dev.begin(), [med](double x) { return std::fabs(x - med); });
  return median(std::move(dev));
}

Summary summarize(const std::vector<double>& v) {
  Summary s;
  if (v.empty()) return s;
  s.n = v.size();
  s.median = median(v);
  s.mad = mad(v, s.median);
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  s.min = *lo;
  s.max = *hi;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(s.n);
  double sq = 0;
  for (double x : v) sq += (x - s.mean) * (x - s.mean);
  const double sd = s.n > 1 ? std::sqrt(sq / double(s.n - 1)) : 0.0;
  s.cv = s.mean != 0 ? sd / std::fabs(s.mean) : 0.0;
  return s;
}

std::vector<bool> outliers(const std::vector<double>& v, double k) {
  std::vector<bool> flags(v.size(), false);
  if (v.size() < 3) return flags;
  const double med = median(v);
  const double scale = 1.4826 * mad(v, med);
  if (scale == 0) return flags;
  for (std::size_t i = 0; i < v.size(); ++i) flags[i] = std::fabs(v[i] - med) > k * scale;
  return flags;
}

double r_squared(const std::vector<double>& measured, const std::vector<double>& predicted) {
  if (measured.empty()) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0;
  for (double v : measured) mean += v;
  mean /= double(measured.size());
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    ss_res += (measured[i] - predicted[i]) * (measured[i] - predicted[i]);
    ss_tot += (measured[i] - mean) * (measured[i] - mean);
  }
  return ss_tot > 0 ? 1.0 - ss_res / ss_tot : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace volperf::stats
