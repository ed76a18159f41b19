#include "model/features.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

namespace volperf::model {
namespace {

double base_value(std::string_view name, const Device& d, const Workload& w) {
  if (name == "bw") return d.vendor_bandwidth_gbs;
  if (name == "mbw") return std::isnan(d.measured_bandwidth_gbs) ? d.vendor_bandwidth_gbs : d.measured_bandwidth_gbs;
  if (name == "cores") return d.stream_processors;
  if (name == "clock") return d.clock_mhz;
  if (name == "flops") return d.fp32_gflops;
  if (name == "cores_clock") return d.stream_processors * d.clock_mhz;
  if (name == "gpu") return d.device_type == "gpu" ? 1.0 : 0.0;
  if (name == "size") return w.bytes;
  if (name == "res") return w.voxels;
  if (name == "fill") return w.fill;
  if (name == "samples") return w.samples;
  if (name == "rays") return w.rays;
  if (name == "working_set") return w.working_set;
  throw std::invalid_argument("unknown feature '" + std::string(name) + "'");
}

bool is_base(std::string_view n) {
  for (const char* b : {"bw", "mbw", "cores", "clock", "flops", "cores_clock", "gpu", "size", "res", "fill", "samples", "rays",
                        "working_set"})
    if (n == b) return true;
  return false;
}

bool is_simple(std::string_view n) {
  if (n.rfind("log_", 0) == 0 || n.rfind("sqrt_", 0) == 0) n.remove_prefix(n.find('_') + 1);
  return is_base(n);
}

double simple_value(std::string_view n, const Device& d, const Workload& w) {
  if (n.rfind("log_", 0) == 0) {
    const double v = base_value(n.substr(4), d, w);
    return v > 0 ? std::log(v) : missing;
  }
  if (n.rfind("sqrt_", 0) == 0) {
    const double v = base_value(n.substr(5), d, w);
    return v >= 0 ? std::sqrt(v) : missing;
  }
  return base_value(n, d, w);
}

std::string_view categorical_value(std::string_view name, const Device& d) {
  return name == "vendor" ? std::string_view(d.vendor) : std::string_view(d.architecture);
}

}  // namespace

bool is_categorical(std::string_view name) { return name == "vendor" || name == "architecture"; }

bool is_feature(std::string_view name) {
  if (is_categorical(name)) return true;
  const auto star = name.find('*');
  if (star == std::string_view::npos) return is_simple(name);
  return is_simple(name.substr(0, star)) && is_feature(name.substr(star + 1)) && !is_categorical(name.substr(star + 1));
}

double numeric_feature(std::string_view name, const Device& d, const Workload& w) {
  const auto star = name.find('*');
  if (star == std::string_view::npos) return simple_value(name, d, w);
  return simple_value(name.substr(0, star), d, w) * numeric_feature(name.substr(star + 1), d, w);
}

Design::Design(std::vector<std::string> features, const Dataset& data, const std::vector<std::size_t>& rows)
    : features_(std::move(features)) {
  for (const auto& f : features_) {
    if (!is_feature(f)) throw std::invalid_argument("unknown feature '" + f + "'");
    Term t{f, {}};
    if (is_categorical(f)) {
      std::map<std::string, int> count;
      for (std::size_t r : rows) {
        const auto level = categorical_value(f, data.devices[std::size_t(data.rows[r].device)]);
        if (!level.empty()) ++count[std::string(level)];
      }
      std::string baseline;
      int most = -1;
      for (const auto& [level, n] : count)
        if (n > most) most = n, baseline = level;
      for (const auto& [level, n] : count)
        if (level != baseline) {
          t.levels.push_back(level);
          columns_.push_back(f + "=" + level);
        }
    } else {
      columns_.push_back(f);
    }
    terms_.push_back(std::move(t));
  }
}

bool Design::row(const Device& d, const Workload& w, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const {
  Eigen::Index c = 0;
  for (const auto& t : terms_) {
    if (is_categorical(t.feature)) {
      const auto level = categorical_value(t.feature, d);
      for (const auto& l : t.levels) out[c++] = level == l ? 1.0 : 0.0;
      continue;
    }
    const double v = numeric_feature(t.feature, d, w);
    if (!std::isfinite(v)) return false;
    out[c++] = v;
  }
  return true;
}

const std::vector<double>& FeatureColumns::column(const std::string& feature) const {
  std::lock_guard lock(mutex_);
  auto [it, fresh] = columns_.try_emplace(feature);
  if (fresh) {
    it->second.resize(data_.rows.size());
    for (std::size_t r = 0; r < data_.rows.size(); ++r) {
      const Observation& o = data_.rows[r];
      it->second[r] = is_categorical(feature) ? 0.0
                                              : numeric_feature(feature, data_.devices[std::size_t(o.device)],
                                                                data_.workloads[std::size_t(o.workload)]);
    }
  }
  return it->second;  // std::map nodes never move, so the reference outlives the lock
}

bool Design::row(const Dataset& data, std::size_t r, const std::vector<const std::vector<double>*>& columns,
                 Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const {
  Eigen::Index c = 0;
  for (std::size_t i = 0; i < terms_.size(); ++i) {
    const auto& t = terms_[i];
    if (is_categorical(t.feature)) {
      const auto level = categorical_value(t.feature, data.devices[std::size_t(data.rows[r].device)]);
      for (const auto& l : t.levels) out[c++] = level == l ? 1.0 : 0.0;
      continue;
    }
    const double v = (*columns[i])[r];
    if (!std::isfinite(v)) return false;
    out[c++] = v;
  }
  return true;
}

DesignData build(const Design& design, const Dataset& data, const std::vector<std::size_t>& rows, bool log_time,
                 const FeatureColumns& columns) {
  std::vector<const std::vector<double>*> values;
  for (const auto& f : design.features()) values.push_back(&columns.column(f));
  DesignData out;
  out.x.resize(Eigen::Index(rows.size()), design.width());
  out.y.resize(Eigen::Index(rows.size()));
  Eigen::Index k = 0;
  for (std::size_t r : rows) {
    if (!design.row(data, r, values, out.x.row(k))) continue;
    out.y[k] = log_time ? std::log(data.rows[r].time_ms) : data.rows[r].time_ms;
    out.rows.push_back(r);
    ++k;
  }
  out.x.conservativeResize(k, Eigen::NoChange);
  out.y.conservativeResize(k);
  return out;
}

DesignData build(const Design& design, const Dataset& data, const std::vector<std::size_t>& rows, bool log_time) {
  DesignData out;
  out.x.resize(Eigen::Index(rows.size()), design.width());
  out.y.resize(Eigen::Index(rows.size()));
  Eigen::Index k = 0;
  for (std::size_t r : rows) {
    const Observation& o = data.rows[r];
    if (!design.row(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)], out.x.row(k))) continue;
    out.y[k] = log_time ? std::log(o.time_ms) : o.time_ms;
    out.rows.push_back(r);
    ++k;
  }
  out.x.conservativeResize(k, Eigen::NoChange);
  out.y.conservativeResize(k);
  return out;
}

}  // namespace volperf::model
