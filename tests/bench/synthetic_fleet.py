#!/usr/bin/env python3
"""A synthetic fleet for the cross-validation benchmark (tests/bench/cv_scale.sh).

N devices x 20 workloads (5 kernel families x 4 sizes), written in volperf's plain import format:
  time = work(workload) x speed(device) x vendor effect x noise
with speed following bandwidth and compute (a roofline-like power law), a per-vendor factor, and
log-normal noise (sigma 0.15). Deterministic for a given seed.

  tests/bench/synthetic_fleet.py N OUT_DIR [--seed S] [--shape SHAPE]
SHAPE varies what the reports' fast paths could have been tuned to (issue: reports of any shape):
  base        three vendors, no architecture, every device runs every workload (the original generator)
  archs1      one architecture label for every device
  archs50     50 architecture labels (a few devices each), with per-architecture speed effects
  missing     architecture, memory and price left empty on a random half of the devices
  unbalanced  each device runs a random 30-100 % of the workloads (a workload keeps >= 3 devices)
  repeated    every device's specifications appear on four devices (other keys, other noise)
  ties        specifications on a coarse grid, so many devices share bandwidth, cores or both; times
              rounded to 2 significant digits, so many are equal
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
SHAPES = ["base", "archs1", "archs50", "missing", "unbalanced", "repeated", "ties"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("n", type=int)
    p.add_argument("out")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--shape", default="base", choices=SHAPES)
    a = p.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    shape = a.shape
    devices = []
    arch_effect = {f"Arch{k:02d}": math.exp(rng.gauss(0, 0.2)) for k in range(50)}
    for i in range(a.n):
        vendor, effect = VENDORS[i % len(VENDORS)]
        if shape == "repeated" and i % 4:
            base = devices[i - i % 4]
            devices.append((f"dev{i:04d}", base[1], f"Synthetic {base[1]} {i:04d}", "gpu") + base[4:])
            continue
        if shape == "ties":
            bw = rng.choice([100, 200, 400, 800, 1600])
            cores = rng.choice([1024, 2048, 4096, 8192])
            clock = rng.choice([1200, 1800])
        else:
            bw = round(math.exp(rng.uniform(math.log(50), math.log(3000))), 1)
            cores = int(round(math.exp(rng.uniform(math.log(256), math.log(16384))) / 64) * 64) or 64
            clock = round(rng.uniform(900, 2500))
        flops = round(2 * cores * clock / 1000, 1)
        arch, vram, price = "", "", ""
        if shape == "archs1":
            arch = "Arch00"
        elif shape == "archs50":
            arch = f"Arch{i % 50:02d}"
            effect *= arch_effect[arch]
        elif shape == "missing":
            if rng.random() < 0.5:
                arch, vram, price = f"{vendor}Gen{i % 3}", str(rng.choice([8, 16, 24, 48])), str(rng.randint(200, 9000))
        devices.append((f"dev{i:04d}", vendor, f"Synthetic {vendor} {i:04d}", "gpu", cores, bw, clock, flops, effect,
                        arch, vram, price))
    with open(os.path.join(a.out, "devices.csv"), "w") as f:
        f.write("device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,fp32_gflops,"
                "architecture,vram_gb,price_usd\n")
        for d in devices:
            f.write(",".join(str(x) for x in d[:8] + d[9:12]) + "\n")
    runs = {d[0]: set(range(len(FAMILIES) * len(SIZES))) for d in devices}
    if shape == "unbalanced":
        w = len(FAMILIES) * len(SIZES)
        for d in devices:
            runs[d[0]] = set(rng.sample(range(w), max(1, round(w * rng.uniform(0.3, 1.0)))))
        for k in range(w):  # every workload keeps at least three devices
            while sum(k in r for r in runs.values()) < 3:
                runs[rng.choice(devices)[0]].add(k)
    with open(os.path.join(a.out, "timings.csv"), "w") as f:
        f.write("device,workload,time_ms,workload_bytes\n")
        k = 0
        for name, mem_share, compute_share in FAMILIES:
            for size, nbytes in SIZES:
                work = nbytes / 2**20 * rng.uniform(0.5, 2.0)
                for d in devices:
                    bw, cores, clock, effect = d[5], d[4], d[6], d[8]
                    speed = mem_share / bw + compute_share / (cores * clock / 1e4) + 0.002
                    t = work * speed * effect * math.exp(rng.gauss(0, 0.15)) + 0.01
                    if k not in runs[d[0]]:
                        continue
                    text = f"{float(f'{t:.2g}'):g}" if shape == "ties" else f"{t:.6g}"
                    f.write(f"{d[0]},{name}/k/{size},{text},{nbytes}\n")
                k += 1

if __name__ == "__main__":
    main()
