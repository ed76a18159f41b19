#pragma once
// What a sort-last split costs beyond its slowest part: compositing the parts' partial images over the
// GPUs' interconnect, and uploading a part that is not resident. Nothing here is measured: the catalog has
// no interconnect column, so the link is inferred from the GPU's name, architecture and release date and
// every figure is an assumption the plan states (docs/procurement.md, "More than one GPU").
#include <string>

#include "plan/catalog.hpp"

namespace volperf::plan {

struct Interconnect {
  std::string name;   // "PCIe 4.0 x16", "NVLink 4", ...
  double gbs = 0;     // effective bandwidth per GPU and direction, GB/s (1e9 bytes)
  double latency_us = 0;  // per message
  double host_gbs = 0;    // the host link a part is uploaded over (PCIe; NVLink and Infinity Fabric join GPUs only)
  std::string basis;  // why this link, in words
};

// SXM NVIDIA parts: NVLink of their generation; AMD OAM Instinct parts (CDNA 2 and later with 128 GB or
// more): Infinity Fabric; every other card: PCIe x16 of the generation its release date implies
// (before mid-2019 3.0, to 2024 4.0, from 2025 5.0; Hopper, Blackwell and CDNA 3 and later 5.0).
Interconnect interconnect_of(const CatalogGpu& gpu);
// A measured device without a catalog row: PCIe 4.0 x16, stated.
Interconnect assumed_interconnect();

// Partial images are premultiplied RGBA float (16 bytes per pixel).
inline constexpr double composite_bytes_per_pixel = 16;
// The compositing term is not measured: its relative error is assumed to be 100 % (a factor of 2 either way),
// added in log space to the calibrated band in proportion to its share of the frame.
inline constexpr double compositing_relative_error = 1.0;

struct CompositingCost {
  double ms = 0;
  double bytes_per_gpu = 0;  // bytes the busiest GPU sends or receives
  int rounds = 0;            // binary-swap rounds (log2 N), before the final gather
};

// Binary-swap compositing of `parts` partial images of width x height: log2 N rounds in which every GPU
// exchanges half of its current region with a partner (all links in parallel, full duplex), then the
// display GPU gathers the N - 1 composited tiles. Bytes on the critical path: 2 (1 - 1/N) x image, plus
// one latency per round and per gathered tile; the blending itself (a few FLOP per pixel) is left out.
// One part costs nothing.
CompositingCost compositing_cost(int parts, int width, int height, const Interconnect& link);

// Uploading `bytes` of a part from the host (Interconnect::host_gbs), in ms.
double upload_ms(double bytes, const Interconnect& link);

}  // namespace volperf::plan
