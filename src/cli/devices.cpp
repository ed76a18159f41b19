// volperf devices: every OpenCL platform and device with the attributes the planner uses.
#include <filesystem>
#include <optional>

#include "bench/bench.hpp"
#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "device/discovery.hpp"
#include "device/session.hpp"

namespace volperf::cli {
namespace {

struct DevicesOptions {
  bool check = false;
};

// Builds and runs the probe kernel; returns an empty string when the device works, else the reason.
std::string probe(const device::DeviceInfo& info) {
  try {
    device::Session session(info);
    cl::Program& program = session.program({"kernels/probe.cl"});
    const std::size_t n = 256;
    const cl_uint seed = 0x5eedu;
    cl::Buffer out(session.context(), CL_MEM_WRITE_ONLY, n * sizeof(cl_uint));
    cl::Kernel kernel(program, "probe");
    kernel.setArg(0, out);
    kernel.setArg(1, seed);
    session.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n));
    std::vector<cl_uint> host(n);
    session.queue().enqueueReadBuffer(out, CL_TRUE, 0, n * sizeof(cl_uint), host.data());
    for (cl_uint i = 0; i < n; ++i)
      if (host[i] != ((i * 2654435761u) ^ seed)) return "probe kernel returned a wrong value at " + std::to_string(i);
    return "";
  } catch (const Error& e) {
    return e.what();
  } catch (const cl::Error& e) {
    return std::string(e.what()) + ": " + device::cl_error_name(e.err());
  }
}

// The latest `volperf bench` figures beside the derived ones; null where nothing was measured.
void add_measured(nlohmann::json& j, const std::optional<bench::MeasuredFigures>& f) {
  auto value = [](const std::optional<bench::MeasuredFigure>& m) { return m ? nlohmann::json(m->value) : nullptr; };
  auto run = [](const std::optional<bench::MeasuredFigure>& m) { return m ? nlohmann::json(m->run_uuid) : nullptr; };
  j["measured_bandwidth_gbs"] = f ? value(f->bandwidth_gbs) : nullptr;
  j["measured_fp32_gflops"] = f ? value(f->fp32_gflops) : nullptr;
  j["measured_launch_latency_us"] = f ? value(f->launch_latency_us) : nullptr;
  j["measured_at"] = f ? nlohmann::json(f->measured_at) : nullptr;
  j["measured_run"] = f ? nlohmann::json(f->run_uuid) : nullptr;
  j["measured_runs"] = f ? nlohmann::json{{"bandwidth", run(f->bandwidth_gbs)},
                                          {"fp32", run(f->fp32_gflops)},
                                          {"launch_latency", run(f->launch_latency_us)}}
                         : nullptr;
}

void run_devices(const Globals& g, const DevicesOptions& o) {
  const auto devices = device::discover();
  // Listing devices never creates a database; one that exists is only read.
  std::optional<store::Database> db;
  if (std::filesystem::exists(g.db_path)) db.emplace(store::Database::open(g.db_path, {.create = false, .read_only = true}));
  nlohmann::json list = nlohmann::json::array();
  Table table({"sel", "type", "name", "platform", "CUs", "stream proc.", "rule", "MHz", "global mem",
               "max alloc", "meas. GB/s", "meas. GFLOPS", "fingerprint"});
  std::size_t usable = 0;
  for (const auto& d : devices) {
    nlohmann::json j = device::to_json(d);
    const auto measured = db ? bench::latest_figures(*db, d.fingerprint) : std::nullopt;
    add_measured(j, measured);
    auto figure = [](const std::optional<bench::MeasuredFigure>& m) { return m ? format_fixed(m->value, 1) : "-"; };
    std::string status;
    if (o.check) {
      status = probe(d);
      j["usable"] = status.empty();
      if (!status.empty()) j["unusable_reason"] = status;
      if (status.empty()) ++usable;
    }
    list.push_back(j);
    table.add({d.selector(), device::to_string(d.type), d.name, d.platform_name, std::to_string(d.compute_units),
               std::to_string(d.cores.stream_processors), d.cores.rule, std::to_string(d.max_clock_mhz),
               format_bytes(double(d.global_mem_bytes)), format_bytes(double(d.max_alloc_bytes)),
               figure(measured ? measured->bandwidth_gbs : std::nullopt),
               figure(measured ? measured->fp32_gflops : std::nullopt), d.fingerprint});
    if (o.check && !status.empty()) log::warn("device " + d.selector() + " '" + d.name + "' is unusable: " + status);
  }
  if (g.json)
    print_json({{"devices", list}});
  else
    table.print();
  if (o.check && usable == 0)
    throw Error(ErrorKind::NoDevice, "no OpenCL device passed the probe kernel; check the driver installation");
}

void setup_devices(CLI::App& parent, Globals& g) {
  auto opts = std::make_shared<DevicesOptions>();
  CLI::App* cmd = parent.add_subcommand("devices", "List OpenCL platforms and devices with derived core counts");
  cmd->add_flag("--check", opts->check, "also compile and run a probe kernel on each device");
  cmd->callback([&g, opts] { run_devices(g, *opts); });
}

VOLPERF_COMMAND("devices", setup_devices);

}  // namespace
}  // namespace volperf::cli
