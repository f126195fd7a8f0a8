#!/usr/bin/env python3
"""Runs the relray benchmark target and prints per-item costs and ratios of medians
against the baseline measured in the same run (raw Embree tracing of the same primary
rays). Usage: tools/bench.py [build/bench/relray_bench] [repetitions]

tools/bench.py --speed [build/bench/relray_bench] [repetitions] [build/relray]: issue 10's
table instead: raw Embree on relray's own primary and shadow rays (single rays and
packets) against relray with effects off and in full, default scene and a 1M-triangle
scene at 1920x1080, 1 spp; medians of interleaved repetitions, and the medians of ratios
taken within each repetition of a, c, b, a run back to back (BM_SpeedPaired); thread
scaling; start-up; the load rate of a 1M-triangle inline mesh.

tools/bench.py --trace [build/bench/relray_bench] [repetitions]: issue 26's table (the one
in docs/benchmarks.md), in markdown: `relray trace` on 500,000 rays of the default scene
against raw Embree on the same rays, and the EXR write's share of a 1080p 1-spp render per
compression, zip level and thread count; medians of interleaved repetitions, with the
machine and its load (os.getloadavg before and after) stated."""
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time


def speed(exe, reps, cli):
    load0 = os.getloadavg()
    out = subprocess.run([exe, "--benchmark_filter=BM_Speed", "--benchmark_format=json",
                          f"--benchmark_repetitions={reps}", "--benchmark_enable_random_interleaving=true"],
                         check=True, capture_output=True, text=True).stdout
    # Each run's time is its manual time (bench/speed_bench.cpp): the process's CPU time for
    # the Embree baselines, the loop thread's CPU time for relray on one thread (so that
    # other work on a shared machine does not count), the loop's wall time on two threads.
    runs = {}
    extra = {}
    paired = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"].replace("/iterations:1", "").replace("/manual_time", "")
        if name.startswith("BM_SpeedPaired/"):
            paired.setdefault(int(name.split("/")[1]), []).append((b["c_over_a"], b["time_c_over_b"]))
            continue
        runs.setdefault(name, []).append(b["items_per_second"] / 1e6)
        extra[name] = b
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"{'run':36s} {'Mrays/s':>8s} {'min':>6s} {'max':>6s} {'n':>3s}")
    for k in sorted(runs):
        v = runs[k]
        print(f"{k:36s} {med[k]:8.2f} {min(v):6.2f} {max(v):6.2f} {len(v):3d}")
    print()
    report(med, extra, paired)
    speed_table(med, extra, paired, reps, load0, os.getloadavg())


def speed_table(med, extra, paired, reps, load0, load1):
    # The same figures as one markdown table (docs/benchmarks.md), with the machine and its
    # load (1-minute load average before and after the benchmark run).
    print()
    print(f"Machine: {machine()}; load average {load0[0]:.2f} before, {load1[0]:.2f} after (1-minute); "
          f"medians of {reps} interleaved repetitions, Mrays/s unless stated.")
    print()
    print("| 1920x1080, 1 spp | default scene | 1M triangles |")
    print("|---|---|---|")
    cols = (0, 1)
    g = lambda k: [med.get(k.format(m=m)) for m in cols]
    def row(label, vals, fmt="{:.2f}"):
        print(f"| {label} | " + " | ".join(fmt.format(v) if v is not None else "" for v in vals) + " |")
    e = [extra.get(f"BM_SpeedRelrayFull/{m}/1", {}) for m in cols]
    print("| rays (primary + shadow) | " + " | ".join(f"{int(x.get('primary', 0))} + {int(x.get('shadow', 0))}" for x in e) + " |")
    width = int(e[0].get("packet_width", 0))
    row("(a) Embree alone, single rays", g("BM_SpeedBaselineSingle/{m}"))
    pk = [max(med.get(f"BM_SpeedBaselinePacket16/{m}", 0), med.get(f"BM_SpeedBaselinePacket8/{m}", 0)) for m in cols]
    row(f"(a) Embree alone, packets of {width}", pk)
    row("(b) relray, effects off, 1 thread", g("BM_SpeedRelrayEffectsOff/{m}/1"))
    row("(c) relray, full, 1 thread", g("BM_SpeedRelrayFull/{m}/1"))
    c1, c2 = g("BM_SpeedRelrayFull/{m}/1"), g("BM_SpeedRelrayFull/{m}/2")
    print("| (c) relray, full, 2 threads | " + " | ".join(f"{b:.2f} (x{b / a:.2f})" for a, b in zip(c1, c2)) + " |")
    a1, b1 = g("BM_SpeedBaselineSingle/{m}"), g("BM_SpeedRelrayEffectsOff/{m}/1")
    row("c / a (single rays)", [c / a for c, a in zip(c1, a1)])
    row(f"c / a (packets of {width})", [c / a for c, a in zip(c1, pk)])
    row("time c / b", [b / c for b, c in zip(b1, c1)], "{:.3f}")
    if all(m in paired for m in cols):
        ca = [[p[0] for p in paired[m]] for m in cols]
        cb = [[p[1] for p in paired[m]] for m in cols]
        print("| c / a (single rays), paired | " + " | ".join(
            f"{statistics.median(v):.2f} ({min(v):.2f}-{max(v):.2f})" for v in ca) + " |")
        print("| time c / b, paired | " + " | ".join(
            f"{statistics.median(v):.3f} ({min(v):.3f}-{max(v):.3f})" for v in cb) + " |")


def report(med, extra, paired):
    for mesh, label in ((0, "default scene"), (1, "1M-triangle scene")):
        a1 = med.get(f"BM_SpeedBaselineSingle/{mesh}")
        a16 = max(med.get(f"BM_SpeedBaselinePacket16/{mesh}", 0), med.get(f"BM_SpeedBaselinePacket8/{mesh}", 0))
        b = med.get(f"BM_SpeedRelrayEffectsOff/{mesh}/1")
        c = med.get(f"BM_SpeedRelrayFull/{mesh}/1")
        c2 = med.get(f"BM_SpeedRelrayFull/{mesh}/2")
        e = extra.get(f"BM_SpeedRelrayFull/{mesh}/1", {})
        print(f"{label}, 1920x1080, 1 spp, 1 thread: {int(e.get('primary', 0))} primary + "
              f"{int(e.get('shadow', 0))} shadow rays (baseline the same rays: {bool(e.get('same_rays'))}), "
              f"packets of {int(e.get('packet_width', 0))}")
        print(f"  (a) Embree alone, single rays {a1:.2f} Mrays/s; best packets {a16:.2f}")
        print(f"  (b) relray effects off {b:.2f};  (c) relray full {c:.2f};  2 threads {c2:.2f} "
              f"(x{c2 / c:.2f}, wall time against 1 thread's CPU time)")
        print(f"  c/a(single) = {c / a1:.2f}   c/a(packets) = {c / a16:.2f}   "
              f"time c/b = {b / c:.3f} (target <= 1.15)")
        if mesh in paired:
            ca = [p[0] for p in paired[mesh]]
            cb = [p[1] for p in paired[mesh]]
            print(f"  paired (a, c, b, a back to back, {len(ca)} repetitions): c/a(single) median "
                  f"{statistics.median(ca):.2f} (min {min(ca):.2f}, max {max(ca):.2f}); time c/b median "
                  f"{statistics.median(cb):.3f} (min {min(cb):.3f}, max {max(cb):.3f})")


def mesh_load(exe, reps):
    # Issue 10 point 5: loading the 1M-triangle inline mesh scene (bench/mesh_load_bench.cpp).
    out = subprocess.run([exe, "--benchmark_filter=BM_InlineMeshLoad", "--benchmark_format=json",
                          f"--benchmark_repetitions={reps}"], check=True, capture_output=True, text=True).stdout
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            runs.setdefault(b["run_name"].split("/")[1], []).append(b)
    med = lambda k, f: statistics.median(f(b) for b in runs[k])
    print(f"inline mesh load, 1M triangles ({med('0', lambda b: b['text_MiB']):.1f} MiB of text): "
          f"{med('0', lambda b: b['items_per_second']) / 1e6:.2f} M triangles/s parsed and checked, "
          f"{med('1', lambda b: b['items_per_second']) / 1e6:.2f} M/s with the Embree BVH (process CPU; "
          f"wall {med('0', lambda b: b['wall_ms']):.0f} / {med('1', lambda b: b['wall_ms']):.0f} ms); "
          f"Embree holds {med('1', lambda b: b['embree_MiB']):.0f} MiB, the mesh "
          f"{med('1', lambda b: b['mesh_MiB']):.0f} MiB (medians of {reps}; target >= 1 M/s)")


def startup(reps, cli):
    # Start-up: CPU time (user + sys of the child) and wall time, medians of `reps` runs.
    def child(cmd):
        cpu, wall = [], []
        for _ in range(int(reps)):
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            wall.append(time.perf_counter() - t0)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.append((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
        return statistics.median(cpu) * 1e3, statistics.median(wall) * 1e3
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as d:
        v = child([cli, "--version"])
        one = child([cli, "render", os.path.join(root, "scenes", "default.json"), "--set",
                     "camera.resolution=[1,1]", "--spp", "1", "--set", "output.aovs=[]", "-o",
                     os.path.join(d, "one.exr")])
    print(f"start-up: relray --version {v[0]:.0f} ms CPU ({v[1]:.0f} ms wall); 1-pixel render "
          f"{one[0]:.0f} ms CPU ({one[1]:.0f} ms wall) (medians of {reps})")


def machine():
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} logical cores"


def trace_table(exe, reps):
    # Issue 26 items 5-7 (bench/trace_bench.cpp, bench/render_write_bench.cpp).
    load0 = os.getloadavg()
    out = subprocess.run([exe, "--benchmark_filter=BM_Trace|BM_RenderThenWrite", "--benchmark_format=json",
                          f"--benchmark_repetitions={reps}", "--benchmark_enable_random_interleaving=true"],
                         check=True, capture_output=True, text=True).stdout
    load1 = os.getloadavg()
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"].replace("/iterations:1", "").replace("/manual_time", "")
        runs.setdefault(name, []).append(b)
    med = lambda name, key: statistics.median(b[key] for b in runs[name])
    rng = lambda name, key, f: f"{f(min(b[key] for b in runs[name]))}-{f(max(b[key] for b in runs[name]))}"
    mr = lambda v: f"{v / 1e6:.3f}"
    a = med("BM_TraceBaselineEmbree", "items_per_second")
    b = med("BM_TraceAnswers", "items_per_second")
    c1 = med("BM_TraceCli/1/0", "items_per_second")
    c2 = med("BM_TraceCli/2/0", "items_per_second")
    c2cpu = med("BM_TraceCli/2/0", "cpu_s")
    setup = med("BM_TraceCli/1/1", "cpu_s")
    n = int(runs["BM_TraceCli/1/0"][0]["items_per_second"] * runs["BM_TraceCli/1/0"][0]["real_time"] / 1e3 + 0.5)
    e = runs["BM_TraceBaselineEmbree"][0]
    print(f"Machine: {machine()}; load average {load0[0]:.2f} before, {load1[0]:.2f} after "
          f"(1-minute); medians of {reps} interleaved repetitions, ranges in brackets.")
    print()
    print("| measurement | median | range | ratio |")
    print("|---|---|---|---|")
    print(f"| **`relray trace`, default scene: {int(e['primary'])} rays ({int(e['shadow'])} shadow rays)** | | | |")
    print(f"| (a) Embree alone, the same rays, 1 thread, M rays/s | {mr(a)} | "
          f"{rng('BM_TraceBaselineEmbree', 'items_per_second', mr)} | 1 |")
    print(f"| (b) relray's answers (RayTracer::answer), 1 thread, M rays/s | {mr(b)} | "
          f"{rng('BM_TraceAnswers', 'items_per_second', mr)} | b/a {b / a:.3f} |")
    print(f"| (c) `relray trace` whole (read, answer, write; set-up included), 1 thread, M rays/s of CPU | "
          f"{mr(c1)} | {rng('BM_TraceCli/1/0', 'items_per_second', mr)} | c/a {c1 / a:.3f} |")
    print(f"| (c) the same without its set-up ({setup * 1e3:.0f} ms of CPU: a list of one ray), M rays/s of CPU | "
          f"{mr(n / (n / c1 - setup))} | | c/a {n / (n / c1 - setup) / a:.3f} |")
    print(f"| (c) `relray trace` whole, 2 threads, M rays/s of wall time | {mr(c2)} | "
          f"{rng('BM_TraceCli/2/0', 'items_per_second', mr)} | x{c2 / c1:.2f} of 1 thread |")
    print(f"| (c) the same, M rays/s of process CPU time (both threads) | {mr(n / c2cpu)} | | |")
    names = sorted(k for k in runs if k.startswith("BM_RenderThenWrite1080p"))
    before = med("BM_RenderThenWrite1080p/3/4/1", "write_cpu_s") if "BM_RenderThenWrite1080p/3/4/1" in runs else None
    print(f"| **1920x1080 1-spp render of the default scene + its EXR (6 channels)** | | | |")
    for name in names:
        label = runs[name][0].get("label", name)
        w = med(name, "write_cpu_s")
        ratio = f"write CPU x{w / before:.2f} of ZIP level 4" if before else ""
        print(f"| {label}: the write's share of CPU (write {w * 1e3:.0f} ms, render "
              f"{med(name, 'render_cpu_s') * 1e3:.0f} ms; {med(name, 'size_MiB'):.2f} MiB) | "
              f"{100 * med(name, 'write_share'):.1f} % | {rng(name, 'write_share', lambda v: f'{100 * v:.1f}')} % | "
              f"{ratio} |")

if len(sys.argv) > 1 and sys.argv[1] == "--trace":
    a = sys.argv[2:]
    trace_table(a[0] if len(a) > 0 else "build/bench/relray_bench", a[1] if len(a) > 1 else "5")
    sys.exit(0)

if len(sys.argv) > 1 and sys.argv[1] == "--speed":
    a = sys.argv[2:]
    speed(a[0] if len(a) > 0 else "build/bench/relray_bench", a[1] if len(a) > 1 else "5",
          a[2] if len(a) > 2 else "build/relray")
    startup(a[1] if len(a) > 1 else "5", a[2] if len(a) > 2 else "build/relray")
    mesh_load(a[0] if len(a) > 0 else "build/bench/relray_bench", a[1] if len(a) > 1 else "5")
    sys.exit(0)

exe = sys.argv[1] if len(sys.argv) > 1 else "build/bench/relray_bench"
reps = sys.argv[2] if len(sys.argv) > 2 else "5"
out = subprocess.run([exe, "--benchmark_filter=-BM_Speed|BM_InlineMeshLoad|BM_Trace|BM_RenderThenWrite", "--benchmark_format=json", f"--benchmark_repetitions={reps}",
                      "--benchmark_report_aggregates_only=true"],
                     check=True, capture_output=True, text=True).stdout
rows = {}
counters = {}
sequences = {}
for b in json.loads(out)["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"]
    ips = b.get("items_per_second")
    rows[name] = 1e9 / ips if ips else None  # ns per item
    if "later_over_first" in b:
        counters[name] = (b["later_over_first"], b["later_overhead_ms"])
    if "sequence_over_100_loops" in b:
        sequences[name] = (b["sequence_over_100_loops"], b["sequence_s"], b["hundred_loops_s"], b["wall_ratio"])

base = rows.get("BM_BaselineEmbreePrimary")
print(f"{'benchmark':40s} {'ns/item (median)':>18s} {'x baseline':>12s}")
for name, ns in rows.items():
    ratio = f"{ns / base:12.2f}" if (ns and base) else " " * 12
    print(f"{name:40s} {ns:18.1f} {ratio}")
print("baseline: BM_BaselineEmbreePrimary = one Embree closest-hit query per primary ray, no shading")
for name, (ratio, over) in counters.items():
    print(f"{name}: frames 2..10, whole frame / frame 1's tile loop = {ratio:.2f} (median); "
          f"time outside the tile loop {over:.3f} ms per frame")
for name, (ratio, seq, loops, wall) in sequences.items():
    print(f"{name}: 100-frame sequence (set-up, EXR writes) / 100 x one frame = {ratio:.3f} in CPU time "
          f"(median; {seq:.2f} s vs {loops:.2f} s; target <= 1.1), {wall:.3f} in wall time")
