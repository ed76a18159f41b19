// The named models. The two thesis models are configured exactly as the thesis describes them
// (sections 3.3.3, 4.2.3, 4.2.4): OLS on vendor figures, linear time, no constraint, so they keep their
// known weaknesses (negative predictions for small volumes, the AMD failure).
#include <stdexcept>

#include "core/util.hpp"
#include "model/linear_model.hpp"
#include "model/model_impl.hpp"

namespace volperf::model {

using Pool = LinearSpec::Pool;

std::string to_string(Scheme scheme) {
  return scheme == Scheme::UnseenGpu ? "logo" : scheme == Scheme::UnseenVolume ? "lovo" : "transfer";
}

namespace {

// Device terms a cross-validation may choose from: vendor and measured figures, their logs, a vendor
// or architecture term (the thesis's 4.3 suggestion), and size interactions (small kernels are
// latency-bound, large ones bandwidth-bound).
const std::vector<std::string> device_pool = {"log_bw",   "log_mbw",   "log_cores", "log_clock",    "log_cores_clock",
                                              "log_flops", "vendor",   "architecture"};

std::vector<LinearSpec> linear_specs() {
  std::vector<LinearSpec> specs;
  specs.push_back({"thesis-unseen-volume",
                   "thesis 4.2.3: time ~ bandwidth + cores + log(file size), one OLS fit across devices and volumes",
                   false, Pool::All, {"bw", "cores", "log_size"}, {}});
  specs.push_back({"thesis-unseen-gpu", "thesis 4.2.4: per volume, time ~ bandwidth + log(cores)", false,
                   Pool::PerWorkload, {"bw", "log_cores"}, {}});
  specs.push_back({"loglog-unseen-gpu",
                   "per workload, log time ~ device terms chosen by nested CV (a power law cannot go negative)",
                   true, Pool::PerWorkload, {}, device_pool});
  auto pooled = device_pool;
  for (const char* f : {"log_bw*log_size", "log_cores_clock*log_size", "log_clock*log_size"}) pooled.push_back(f);
  // A GPU's offset from a CPU and its launch overhead (small kernels gain less): constant, so never
  // chosen, on data of one device type; the CPU-to-GPU transfer's terms otherwise.
  for (const char* f : {"gpu", "gpu*log_size"}) pooled.push_back(f);
  specs.push_back({"pooled-loglog",
                   "log time = workload effect + shared device terms (time = work x speed), terms by nested CV", true,
                   Pool::AbsorbWorkload, {}, pooled});
  // The CPU-to-GPU transfer of a plan reaches catalog GPUs far beyond any imported ones (8 TB/s, vendors
  // none of them had): bandwidth is the one device figure that bounds a memory-bound kernel on both, so
  // this form extrapolates as a power law in it instead of in a clock or a vendor term.
  specs.push_back({"pooled-loglog-bw",
                   "log time = workload effect + a x log bandwidth + a GPU offset (fixed terms: a power law in bandwidth)",
                   true, Pool::AbsorbWorkload, {"gpu", "gpu*log_bw", "log_bw"}, {}});
  auto sized = pooled;
  for (const char* f : {"log_size", "log_size*log_size", "log_res", "fill"}) sized.insert(sized.begin(), f);
  specs.push_back({"pooled-loglog-size",
                   "log time = workload-family effect + size and device terms chosen by nested CV", true,
                   Pool::AbsorbFamily, {}, sized});
  return specs;
}

}  // namespace

const std::vector<ModelInfo>& model_catalog() {
  static const std::vector<ModelInfo> catalog = [] {
    std::vector<ModelInfo> out;
    for (const auto& s : linear_specs()) out.push_back({s.name, s.description, s.name.rfind("thesis-", 0) == 0, false});
    for (auto make : {make_nearest_gpu, make_latency_throughput, make_work_rates, make_naive_ratio}) {
      const auto m = make();
      out.push_back({m->name(), m->description(), false, m->name() == "naive-ratio"});
    }
    return out;
  }();
  return catalog;
}

std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const auto& m : model_catalog()) names.push_back(m.name);
  return names;
}

std::unique_ptr<Model> make_model(const std::string& name) {
  for (auto& s : linear_specs())
    if (s.name == name) return std::make_unique<LinearModel>(std::move(s));
  for (auto make : {make_nearest_gpu, make_latency_throughput, make_work_rates, make_naive_ratio}) {
    auto m = make();
    if (m->name() == name) return m;
  }
  throw std::invalid_argument("unknown model '" + name + "' (known: " + util::join(model_names(), ", ") + ")");
}

}  // namespace volperf::model
