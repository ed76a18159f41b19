#!/usr/bin/env python3
"""A synthetic fleet for the cross-validation benchmark (tests/bench/cv_scale.sh).

N devices x 20 workloads (5 kernel families x 4 sizes), written in volperf's plain import format:
  time = work(workload) x speed(device) x vendor effect x noise
with speed following bandwidth and compute (a roofline-like power law), a per-vendor factor, and
log-normal noise (sigma 0.15). Deterministic for a given seed.

  tests/bench/synthetic_fleet.py N OUT_DIR [--seed S]
writes OUT_DIR/devices.csv and OUT_DIR/timings.csv; import them with
  volperf --db X.sqlite import --source synthetic --devices OUT_DIR/devices.csv --timings OUT_DIR/timings.csv
"""
import argparse
import math
import os
import random

VENDORS = [("NVIDIA", 1.0), ("AMD", 1.25), ("Intel", 1.6)]
FAMILIES = [("stream", 1.0, 0.0), ("stencil", 0.8, 0.2), ("gemm", 0.3, 0.7), ("reduce", 0.9, 0.05), ("raycast", 0.6, 0.4)]
SIZES = [("tiny", 2**20), ("small", 2**23), ("medium", 2**26), ("large", 2**29)]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("n", type=int)
    p.add_argument("out")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    devices = []
    for i in range(a.n):
        vendor, effect = VENDORS[i % len(VENDORS)]
        bw = math.exp(rng.uniform(math.log(50), math.log(3000)))
        cores = int(round(math.exp(rng.uniform(math.log(256), math.log(16384))) / 64) * 64) or 64
        clock = round(rng.uniform(900, 2500))
        flops = round(2 * cores * clock / 1000, 1)
        devices.append((f"dev{i:04d}", vendor, f"Synthetic {vendor} {i:04d}", "gpu", cores, round(bw, 1), clock, flops, effect))
    with open(os.path.join(a.out, "devices.csv"), "w") as f:
        f.write("device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,fp32_gflops\n")
        for d in devices:
            f.write(",".join(str(x) for x in d[:8]) + "\n")
    with open(os.path.join(a.out, "timings.csv"), "w") as f:
        f.write("device,workload,time_ms,workload_bytes\n")
        for name, mem_share, compute_share in FAMILIES:
            for size, nbytes in SIZES:
                work = nbytes / 2**20 * rng.uniform(0.5, 2.0)
                for d in devices:
                    bw, cores, clock, effect = d[5], d[4], d[6], d[8]
                    speed = mem_share / bw + compute_share / (cores * clock / 1e4) + 0.002
                    t = work * speed * effect * math.exp(rng.gauss(0, 0.15)) + 0.01
                    f.write(f"{d[0]},{name}/k/{size},{t:.6g},{nbytes}\n")


if __name__ == "__main__":
    main()
