#!/usr/bin/env python3
"""Ray caster against the machine's ceiling (issue 18; a benchmark, not a test: figures depend on the host).

Part 1 (--ceiling): raw sample rate, no ERT and no ESS, of `volperf render` against the native AVX-512
yardstick tests/bench/native_raycast.cpp (built here with g++ -O3 -march=native -fopenmp, 2 OpenMP threads)
on the same frame, in alternating rounds (native, volperf, native, volperf, ...) so host drift and other
load hit both; per round the ratio volperf / native, then the median and range over rounds.
Part 2 (--today): frame time with ERT and ESS on (the defaults) of this build against another volperf
binary (--before, e.g. the previous commit's build), alternating, on every volume given.

Every line carries the 1-minute load average. The whole run holds /tmp/volperf-bench.lock.

  tests/bench/raycast_ceiling.py --ceiling --volume bonsai=PATH.raw:256x256x256 --dense 256 --rounds 5
  tests/bench/raycast_ceiling.py --today --before /tmp/volperf-old --volumes db/volumes/*.nhdr
"""
import argparse, fcntl, json, os, shlex, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load():
    return open("/proc/loadavg").read().split()[0]


def run(cmd, env=None):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"raycast_ceiling: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    return r.stdout


def native(binary, raw, dims, image, frames, layout, tf, skip):
    out = run([binary, raw, *map(str, dims), "--image", image, "--frames", str(frames), "--layout", layout, "--tf", tf,
               "--skip-transparent", str(skip)],
              env=dict(os.environ, OMP_NUM_THREADS="2"))
    last = out.strip().splitlines()[-1].split()  # key value pairs
    f = dict(zip(last[::2], last[1::2]))
    return float(f["gsamples_per_s"]), float(f["samples_per_frame"]), float(f["median_ms"])


def volperf(binary, volume, image, frames, extra):
    j = json.loads(run([binary, "-q", "--json", "render", volume, "--image", image, "--frames", str(frames), *extra]))
    return j


def spread(xs):
    return f"median {statistics.median(xs):.3f} (range {min(xs):.3f}-{max(xs):.3f}, n {len(xs)})"


def ceiling(a):
    native_bin = os.path.join(a.work, "native_raycast")
    run(["g++", "-O3", "-march=native", "-fopenmp", "-o", native_bin, os.path.join(ROOT, "tests/bench/native_raycast.cpp")])
    volumes = []
    for spec in a.volume:
        name, rest = spec.split("=", 1)
        raw, dims = rest.rsplit(":", 1)
        volumes.append((name, raw, [int(d) for d in dims.split("x")]))
    if a.dense:
        n = a.dense
        name = f"marschner_lobb_{n}"
        if not os.path.exists(os.path.join(a.work, name + ".raw")):
            run([a.volperf, "-q", "volumes", "generate", "--kind", "marschner-lobb", "--dims", str(n), str(n), str(n),
                 "--out", a.work, "--name", name])
        volumes.append(("marschner-lobb (dense)", os.path.join(a.work, name + ".raw"), [n, n, n]))
    for name, raw, dims in volumes:
        nhdr = os.path.join(a.work, os.path.basename(raw).rsplit(".", 1)[0] + ".nhdr")
        target = ["--dims", *map(str, dims), "--type", "uint8"]
        volume = raw if not os.path.exists(nhdr) else nhdr
        for image in a.images:
            # Native without (the yardstick) and with the transparent-floor skip volperf's packet
            # kernel does, volperf between them, in every round.
            nat, nat_skip, ours, ratio, ratio_skip, also, also_ratio = [], [], [], [], [], [], []
            for r in range(a.rounds):
                l0 = load()
                g_native, s_native, _ = native(native_bin, raw, dims, image, a.frames, a.native_layout, a.native_tf, 0)
                j = volperf(a.volperf, volume, image, a.frames,
                            ["--no-ert", "--no-ess", *a.path, *(target if volume == raw else [])])
                g_skip, _, _ = native(native_bin, raw, dims, image, a.frames, a.native_layout, a.native_tf, 1)
                g_ours = j["samples_per_s"] * 1e-9
                if a.also:  # the same build with other options (e.g. --tf-path table), in the same round
                    k = volperf(a.volperf, volume, image, a.frames,
                                ["--no-ert", "--no-ess", *a.path, *a.also, *(target if volume == raw else [])])
                    also.append(k["samples_per_s"] * 1e-9), also_ratio.append(also[-1] / g_native)
                    print(f"  {name} {image} round {r + 1}: volperf {' '.join(a.also)} {also[-1]:.3f} G/s "
                          f"({k['kernel']['tf_path']}), ratio {also_ratio[-1]:.3f}", flush=True)
                nat.append(g_native), nat_skip.append(g_skip), ours.append(g_ours)
                ratio.append(g_ours / g_native), ratio_skip.append(g_ours / g_skip)
                print(f"  {name} {image} round {r + 1}: native {g_native:.3f} G/s ({s_native:.0f} samples), volperf "
                      f"{g_ours:.3f} G/s ({j['samples_per_frame']:.0f} samples, {j['kernel']['variant']}/"
                      f"{j['kernel']['volume_path']}, tf {j['kernel'].get('tf_path', '-')}), native with skip {g_skip:.3f} G/s; ratios {g_ours / g_native:.3f}, "
                      f"{g_ours / g_skip:.3f}; load {l0}/{load()}", flush=True)
            print(f"{name} {image}: native G/s {spread(nat)}; native+skip G/s {spread(nat_skip)}; volperf G/s "
                  f"{spread(ours)}; volperf/native {spread(ratio)}; volperf/(native+skip) {spread(ratio_skip)}")
            if a.also:
                print(f"{name} {image} volperf {' '.join(a.also)}: G/s {spread(also)}; /native {spread(also_ratio)}")


def today(a):
    for volume in a.volumes:
        ratios, new_ms, old_ms = [], [], []
        for r in range(a.rounds):
            l0 = load()
            old = volperf(a.before, volume, a.images[0], a.frames, [])
            new = volperf(a.volperf, volume, a.images[0], a.frames, a.path)
            old_ms.append(old["median_ms"]), new_ms.append(new["median_ms"])
            ratios.append(new["median_ms"] / old["median_ms"])
            path = f"{new['kernel']['variant']}/{new['kernel']['volume_path']}"
            print(f"  {os.path.basename(volume)} round {r + 1}: before {old['median_ms']:.2f} ms, now {new['median_ms']:.2f}"
                  f" ms ({path}), now/before {ratios[-1]:.3f}; load {l0}/{load()}", flush=True)
        print(f"{os.path.basename(volume)} {a.images[0]} ERT+ESS: before ms {spread(old_ms)}; now ms {spread(new_ms)}; "
              f"now/before {spread(ratios)}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ceiling", action="store_true")
    p.add_argument("--today", action="store_true")
    p.add_argument("--volperf", default=os.path.join(ROOT, "build/volperf"))
    p.add_argument("--before", help="the volperf binary to compare with (--today)")
    p.add_argument("--volume", action="append", default=[], help="NAME=RAW:XxYxZ (uint8), for --ceiling")
    p.add_argument("--dense", type=int, default=0, help="also a generated dense Marschner-Lobb N^3 (--ceiling)")
    p.add_argument("--volumes", nargs="*", default=[], help="volume files for --today")
    p.add_argument("--images", nargs="*", default=["512x512", "256x256"])
    p.add_argument("--frames", type=int, default=10)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--volperf-args", default="", help="extra volperf render options (write --volperf-args='--volume-path pairs')")
    p.add_argument("--also-args", default="", help="--ceiling: also time volperf with these options in each round "
                   "(write --also-args='--tf-path table')")
    p.add_argument("--native-layout", default="pairs")
    p.add_argument("--native-tf", default="permute")
    p.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "volperf-ceiling"))
    a = p.parse_args()
    a.path = shlex.split(a.volperf_args)
    a.also = shlex.split(a.also_args)
    os.makedirs(a.work, exist_ok=True)
    lock = open("/tmp/volperf-bench.lock", "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    print(f"# {run([a.volperf, '--version']).strip()}, {os.uname().nodename}, frames {a.frames}, rounds {a.rounds}, "
          f"load {load()}")
    if a.ceiling:
        ceiling(a)
    if a.today:
        if not a.before:
            sys.exit("raycast_ceiling: --today needs --before BINARY")
        today(a)
    print(f"# load at the end {load()}")


if __name__ == "__main__":
    main()
