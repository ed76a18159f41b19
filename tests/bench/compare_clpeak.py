#!/usr/bin/env python3
"""volperf bench against the Debian clpeak (1.1.2), alternated back to back (not part of ctest).

Each round holds /tmp/volperf-bench.lock and runs, in turn: clpeak --global-bandwidth, volperf's
bandwidth benchmarks, a native OpenMP read/copy/triad program (native_stream.c), clpeak --compute-sp,
volperf's fp32_mad, and a native AVX-512 FMA program (native_fma.c, 12 chains per thread); the native
programs only where the host can build and run them. The medians over rounds are compared: best
bandwidth within +-15 % of clpeak's float16 row and against the native best; best FP32 against 85 %
of the 78 GFLOPS reference and against the native ceiling measured in the same rounds.

usage: tests/bench/compare_clpeak.py [--rounds N] [--volperf build/volperf] [--quick]
"""
import argparse
import fcntl
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
LOCK = "/tmp/volperf-bench.lock"


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def clpeak_float16(flag, section):
    out = subprocess.run(["clpeak", flag], capture_output=True, text=True, check=True).stdout
    part = out[out.index(section):]
    return float(re.search(r"float16\s*:\s*([0-9.]+)", part).group(1))


def volperf(binary, db, args):
    cmd = [binary, "--db", db, "--json", "-q", "bench"] + args
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr}")
    return json.loads(proc.stdout)


def native(tmp, name, flags):
    """Builds and runs tests/bench/<name>.c; its stdout, or None where the host cannot."""
    exe = os.path.join(tmp, name)
    if not os.path.exists(exe):
        build = subprocess.run(["gcc", "-O2", "-fopenmp"] + flags + [os.path.join(HERE, name + ".c"), "-o", exe],
                               capture_output=True, text=True)
        if build.returncode != 0:
            return None
    run = subprocess.run([exe], capture_output=True, text=True)
    return run.stdout if run.returncode == 0 else None  # e.g. no AVX-512 on this host


def native_fma(tmp):
    out = native(tmp, "native_fma", ["-mavx512f", "-mfma"])
    return float(out.split()[0]) if out else None


def native_bandwidth(tmp):
    """Best of the medians of read, copy and triad, GB/s."""
    out = native(tmp, "native_stream", ["-O3", "-march=native", "-mprefer-vector-width=512"])
    return max(float(m) for m in re.findall(r"median\s+([0-9.]+)", out)) if out else None


def summary(name, values, unit):
    if not values:
        return f"{name:34s} not measured"
    return (f"{name:34s} median {statistics.median(values):7.2f} {unit}  min {min(values):7.2f}  "
            f"max {max(values):7.2f}  ({', '.join(f'{v:.2f}' for v in values)})")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--volperf", default=os.path.join(HERE, "..", "..", "build", "volperf"))
    p.add_argument("--quick", action="store_true", help="volperf bench --quick instead of its default sizes")
    a = p.parse_args()
    size = ["--quick"] if a.quick else []
    rows = {k: [] for k in ("clpeak_bw", "volperf_bw", "volperf_read16", "native_bw", "clpeak_sp", "volperf_sp",
                            "native")}
    best_rows = []
    with tempfile.TemporaryDirectory() as tmp:
        db = os.path.join(tmp, "compare.sqlite")
        for i in range(a.rounds):
            with open(LOCK, "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)
                before = uptime()
                rows["clpeak_bw"].append(clpeak_float16("--global-bandwidth", "Global memory bandwidth"))
                bw = volperf(a.volperf, db, size + ["--only", "bandwidth_copy", "bandwidth_scale", "bandwidth_add",
                                                      "bandwidth_triad", "bandwidth_read"])
                rows["volperf_bw"].append(bw["bandwidth_gbs"])
                best = max((r for r in bw["results"] if r["status"] == "ok"), key=lambda r: r["value"])
                best_rows.append(f"{best['metric']} width {best['width']}")
                # clpeak's kernel is read-only; volperf's read row at float16 is the like-for-like one.
                read16 = [r["value"] for r in bw["results"] if r["metric"] == "bandwidth_read" and r["width"] == 16
                          and r["status"] == "ok"]
                rows["volperf_read16"] += read16
                native_bw = native_bandwidth(tmp)
                if native_bw is not None:
                    rows["native_bw"].append(native_bw)
                rows["clpeak_sp"].append(clpeak_float16("--compute-sp", "Single-precision compute"))
                sp = volperf(a.volperf, db, size + ["--only", "fp32_mad"])
                rows["volperf_sp"].append(sp["fp32_gflops"])
                native = native_fma(tmp)
                if native is not None:
                    rows["native"].append(native)
                print(f"round {i + 1}: clpeak bw {rows['clpeak_bw'][-1]:.2f}, volperf bw {bw['bandwidth_gbs']:.2f} "
                      f"({best_rows[-1]}), native bw {native_bw}, clpeak sp {rows['clpeak_sp'][-1]:.2f}, volperf sp "
                      f"{sp['fp32_gflops']:.2f}, native {native}\n  before: {before}\n  after:  {uptime()}",
                      flush=True)
    print()
    print(summary("clpeak 1.1.2 global bw float16", rows["clpeak_bw"], "GB/s"))
    print(summary("volperf best bandwidth", rows["volperf_bw"], "GB/s"))
    print(summary("volperf bandwidth_read float16", rows["volperf_read16"], "GB/s"))
    print(summary("native OpenMP read/copy/triad", rows["native_bw"], "GB/s"))
    print(summary("clpeak 1.1.2 compute-sp float16", rows["clpeak_sp"], "GFLOPS"))
    print(summary("volperf best fp32_mad", rows["volperf_sp"], "GFLOPS"))
    print(summary("native AVX-512 FMA, 12 chains", rows["native"], "GFLOPS"))
    bw_ratio = statistics.median(rows["volperf_bw"]) / statistics.median(rows["clpeak_bw"])
    if rows["volperf_read16"]:
        print(f"bandwidth: volperf read float16 / clpeak = "
              f"{statistics.median(rows['volperf_read16']) / statistics.median(rows['clpeak_bw']):.3f}")
    if rows["native_bw"]:
        print(f"bandwidth: volperf / native = {statistics.median(rows['volperf_bw']) / statistics.median(rows['native_bw']):.3f}")
    sp = statistics.median(rows["volperf_sp"])
    print(f"\nbandwidth: volperf / clpeak = {bw_ratio:.3f} (target 0.85..1.15: {'met' if 0.85 <= bw_ratio <= 1.15 else 'NOT met'})")
    print(f"fp32: volperf / 78 GFLOPS = {sp / 78:.3f} (target >= 0.85: {'met' if sp >= 0.85 * 78 else 'NOT met'})")
    if rows["native"]:
        print(f"fp32: volperf / native ceiling = {sp / statistics.median(rows['native']):.3f}")
    print(f"best bandwidth rows: {', '.join(best_rows)}")


if __name__ == "__main__":
    main()
