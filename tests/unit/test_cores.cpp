#include <catch2/catch.hpp>

#include "device/cores.hpp"

using namespace volperf::device;

namespace {
CoreQuery nvidia(unsigned sms, int major, int minor) {
  CoreQuery q;
  q.vendor = "NVIDIA Corporation";
  q.compute_units = sms;
  q.nv_cc_major = major;
  q.nv_cc_minor = minor;
  return q;
}
CoreQuery amd(const char* name, unsigned cus, std::optional<unsigned> simds = 4, std::optional<unsigned> width = 16) {
  CoreQuery q;
  q.vendor = "Advanced Micro Devices, Inc.";
  q.name = name;
  q.compute_units = cus;
  q.amd_simd_per_cu = simds;
  q.amd_simd_width = width;
  q.amd_simd_instruction_width = 1;
  return q;
}
}  // namespace

TEST_CASE("stream processors of known devices", "[cores]") {
  struct Known {
    const char* device;
    CoreQuery query;
    unsigned expected;
  };
  CoreQuery intel_a770;
  intel_a770.vendor = "Intel(R) Corporation";
  intel_a770.name = "Intel(R) Arc(TM) A770 Graphics";
  intel_a770.compute_units = 512;
  CoreQuery intel_b580 = intel_a770;
  intel_b580.name = "Intel(R) Arc(TM) B580 Graphics";
  intel_b580.compute_units = 160;
  CoreQuery cpu;
  cpu.vendor = "AuthenticAMD";
  cpu.type = DeviceType::Cpu;
  cpu.compute_units = 2;
  cpu.native_float_width = 16;

  const std::vector<Known> table = {
      {"GTX 1080 (CC 6.1, 20 SMs)", nvidia(20, 6, 1), 2560},
      {"TITAN X Pascal (CC 6.1, 28 SMs)", nvidia(28, 6, 1), 3584},
      {"GTX 760 Kepler (CC 3.0, 6 SMX)", nvidia(6, 3, 0), 1152},
      {"GTX 560 Ti Fermi (CC 2.1, 8 SMs)", nvidia(8, 2, 1), 384},
      {"Quadro 6000 Fermi (CC 2.0, 14 SMs)", nvidia(14, 2, 0), 448},
      {"Tesla P100 (CC 6.0, 56 SMs)", nvidia(56, 6, 0), 3584},
      {"V100 (CC 7.0, 80 SMs)", nvidia(80, 7, 0), 5120},
      {"A100 (CC 8.0, 108 SMs)", nvidia(108, 8, 0), 6912},
      {"RTX 3090 (CC 8.6, 82 SMs)", nvidia(82, 8, 6), 10496},
      {"H100 SXM (CC 9.0, 132 SMs)", nvidia(132, 9, 0), 16896},
      {"RX 480 (36 CUs x 64)", amd("Ellesmere", 36), 2304},
      {"R9 290 (40 CUs x 64)", amd("Hawaii", 40), 2560},
      {"MI50 gfx906 (60 CUs)", amd("gfx906:sramecc+:xnack-", 60), 3840},
      {"RX 6800 XT gfx1030 (36 WGPs)", amd("gfx1030", 36), 4608},
      {"RX 7900 XTX gfx1100 (48 WGPs)", amd("gfx1100", 48), 6144},
      {"Arc A770 (512 EUs x 8)", intel_a770, 4096},
      {"Arc B580 (160 XVEs x 16)", intel_b580, 2560},
      {"2-core AVX-512 CPU", cpu, 32},
  };
  for (const auto& k : table) {
    INFO(k.device);
    const CoreCount c = derive_stream_processors(k.query);
    CHECK(c.stream_processors == k.expected);
    CHECK(c.exact);
    CHECK_FALSE(c.rule.empty());
  }
}

TEST_CASE("fallback rules say they are guesses", "[cores]") {
  CoreQuery q;
  q.vendor = "NVIDIA Corporation";
  q.compute_units = 10;
  const auto c = derive_stream_processors(q);
  CHECK(c.stream_processors == 1280);
  CHECK_FALSE(c.exact);
  CHECK(c.rule.find("assumed") != std::string::npos);

  const auto gcn = derive_stream_processors(amd("Tahiti", 28, std::nullopt, std::nullopt));
  CHECK(gcn.stream_processors == 1792);  // HD 7950, thesis Table 4.6
  CHECK_FALSE(gcn.exact);
}

TEST_CASE("NVIDIA cores per SM table", "[cores]") {
  CHECK(nvidia_cores_per_sm(3, 5) == 192);
  CHECK(nvidia_cores_per_sm(5, 2) == 128);
  CHECK(nvidia_cores_per_sm(7, 5) == 64);
  CHECK(nvidia_cores_per_sm(8, 9) == 128);
  CHECK(nvidia_cores_per_sm(4, 0) == 0);
}
