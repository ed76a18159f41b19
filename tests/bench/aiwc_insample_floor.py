#!/usr/bin/python3
"""How well can any 'device speed x workload size' model fit the AIWC timings, even in-sample?

A check for the leave-one-GPU-out target (not part of ctest). It fits, on all 1144 GPU timings at once,
log t = work(workload) + speed(device), and the same with each vendor's own workload effects, and prints
their in-sample median relative errors. A model that must also predict an unseen GPU cannot do better
than the in-sample fit of its own form, so these are floors for every model of these forms; only a model
that uses device x workload interactions (nearest-gpu) can get below them.

Usage: /usr/bin/python3 tests/bench/aiwc_insample_floor.py [DIR]   (default db/external/aiwc; needs numpy)
"""
import csv
import sys

import numpy as np


def main() -> None:
    folder = sys.argv[1] if len(sys.argv) > 1 else "db/external/aiwc"
    with open(f"{folder}/aiwc-devices.csv", newline="") as f:
        devices = {r["device"]: r for r in csv.DictReader(f)}
    with open(f"{folder}/aiwc-kernel-times.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["device"] in devices]  # the CPUs have no spec rows
    workloads = sorted({(r["application"], r["kernel"], r["size"]) for r in rows})
    names = sorted(devices)
    w_index = {w: i for i, w in enumerate(workloads)}
    d_index = {d: i for i, d in enumerate(names)}
    vendor = np.array([devices[r["device"]]["vendor"] for r in rows])
    y = np.log([float(r["kernel_time"]) for r in rows])

    def fit(per_vendor: bool) -> np.ndarray:
        groups = sorted(set(vendor)) if per_vendor else [None]
        x = np.zeros((len(rows), len(groups) * len(workloads) + len(names) - 1))
        for k, r in enumerate(rows):
            g = groups.index(vendor[k]) if per_vendor else 0
            x[k, g * len(workloads) + w_index[(r["application"], r["kernel"], r["size"])]] = 1
            d = d_index[r["device"]]
            if d > 0:  # the first device is the reference speed
                x[k, len(groups) * len(workloads) + d - 1] = 1
        beta, *_ = np.linalg.lstsq(x, y, rcond=None)
        return np.abs(np.exp(x @ beta - y) - 1)

    print(f"{len(rows)} timings, {len(names)} GPUs, {len(workloads)} workloads (in-sample fits)")
    for label, per_vendor in (("work(w) + speed(d)", False), ("work(w, vendor) + speed(d)", True)):
        rel = fit(per_vendor)
        by_vendor = ", ".join(f"{v} {100 * np.median(rel[vendor == v]):.1f} %" for v in sorted(set(vendor)))
        print(f"{label:<28} median relative error {100 * np.median(rel):5.1f} %  ({by_vendor})")


if __name__ == "__main__":
    main()
