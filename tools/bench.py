#!/usr/bin/env python3
"""Runs the relray benchmark target (build/bench/relray_bench, Google Benchmark, bench/) and
prints its figures as ratios of medians against baselines measured in the same run.

tools/bench.py --all [build/bench/relray_bench] [repetitions] [--no-write]: issue 26's table,
the one in docs/benchmarks.md, which it replaces there (between its markers) unless
--no-write: relray's render loop against raw Embree on the same rays (bench/speed_bench.cpp,
BM_SpeedPaired) on the default, fig. 7, Duck and 1M-triangle scenes at 1 spp (1920x1080)
and 16 spp (960x540), effects on and off; `relray trace` against raw Embree on the same
rays (bench/trace_bench.cpp); the EXR write's share of a 1080p 1-spp render
(bench/render_write_bench.cpp); each issue-26 target beside its value, met or not; the
machine, its load average before and after, the repetitions (3 by default), medians and
ranges.

tools/bench.py --speed [exe] [repetitions] [build/relray]: the render rows alone (printed,
not written), then start-up times and the load rate of a 1M-triangle inline mesh.
tools/bench.py --trace [exe] [repetitions]: the `relray trace` and EXR-write rows alone.
tools/bench.py --smoke [exe]: the whole table at tiny sizes (RELRAY_BENCH_SMOKE=1), one
repetition, not written; exits 1 unless every baseline cast relray's own rays (ctest
bench.smoke).
tools/bench.py [exe] [repetitions]: the other benchmarks (per-item costs against one Embree
query per primary ray, frame sequences)."""
import datetime
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "benchmarks.md")
BEGIN = "<!-- tools/bench.py --all writes from here to the end marker; a rerun replaces it -->"
END = "<!-- end of tools/bench.py --all -->"

# bench/speed_bench.cpp's SceneId, in the table's column order.
SCENES = ((0, "default"), (2, "fig. 7"), (3, "Duck"), (1, "1M triangles"))
SPPS = (1, 16)


def run(exe, filt, reps, env=None, interleave=False):
    """The iterations of the benchmarks matching `filt`, by name (without /iterations:1 and
    /manual_time), each a list of its repetitions' JSON objects."""
    cmd = [exe, f"--benchmark_filter={filt}", "--benchmark_format=json", f"--benchmark_repetitions={reps}"]
    if interleave:
        cmd.append("--benchmark_enable_random_interleaving=true")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"].replace("/iterations:1", "").replace("/manual_time", "")
        runs.setdefault(name, []).append(b)
    return runs


def machine():
    """The CPU's name with its family and model numbers (virtual machines often name only
    the vendor: "AMD EPYC" covers generations whose single-ray and packet Embree rates differ
    by a third, so the numbers say which one ran), and the logical core count."""
    model = platform.processor() or "unknown CPU"
    fields = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if not line.strip():
                    break  # the first processor's fields only
                key, _, value = line.partition(":")
                fields[key.strip()] = value.strip()
    except OSError:
        pass
    model = fields.get("model name", model)
    if "cpu family" in fields and "model" in fields:
        model += f" (family {fields['cpu family']}, model {fields['model']})"
    return f"{model}, {os.cpu_count()} logical cores"


def commit():
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                               check=True, capture_output=True, text=True).stdout.strip()
        return head + (" with uncommitted changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown commit"


class Stat:
    """Median and range of one counter over a benchmark's repetitions."""

    def __init__(self, values):
        self.v = list(values)
        self.med = statistics.median(self.v) if self.v else None

    def fmt(self, f="{:.2f}"):
        if self.med is None:
            return ""
        if len(self.v) == 1:
            return f.format(self.med)
        return f"{f.format(self.med)} ({f.format(min(self.v))}-{f.format(max(self.v))})"


def speed_runs(exe, reps, env=None):
    # One process per scene and spp: each holds one group's rays (up to 13.7 M rays at 16
    # spp, 2 GB), and each repetition's passes run back to back (BM_SpeedPaired).
    groups = {}
    for spp in SPPS:
        for sid, _ in SCENES:
            r = run(exe, f"^BM_SpeedPaired/{sid}/{spp}/", reps, env)
            groups[(sid, spp)] = r[f"BM_SpeedPaired/{sid}/{spp}"]
    return groups


def trace_runs(exe, reps, env=None):
    return run(exe, "BM_Trace|BM_RenderThenWrite", reps, env, interleave=True)


def verdict(ok, stretch=None):
    s = "**met**" if ok else "**not met**"
    if ok and stretch is not None:
        s += ", stretch met" if stretch else ", stretch not met"
    return s


def speed_rows(groups):
    """The render rows: one section per spp, one column per scene."""
    rows = []
    for spp in SPPS:
        g = {sid: groups[(sid, spp)] for sid, _ in SCENES if (sid, spp) in groups}
        if not g:
            continue
        first = next(iter(g.values()))[0]
        w, h = int(first["width"]), int(first["height"])
        st = lambda key: {sid: Stat(b[key] for b in runs) for sid, runs in g.items()}
        cells = lambda d, f="{:.2f}": [d[sid].fmt(f) if sid in d else "" for sid, _ in SCENES]
        rows.append([f"**{spp} spp, {w}x{h}, 1 thread unless stated; M rays/s**"] + [""] * (len(SCENES) + 1))
        rows.append(["rays per frame: primary + shadow (effects off: all)"] +
                    [f"{int(g[sid][0]['primary'])} + {int(g[sid][0]['shadow'])} ({int(g[sid][0]['off_rays'])})"
                     if sid in g else "" for sid, _ in SCENES] + [""])
        rows.append(["(a1) Embree alone, the same rays, one at a time"] + cells(st("a1")) + [""])
        rows.append(["(a16) Embree alone, the same rays, packets of 16"] + cells(st("a16")) + [""])
        rows.append(["(b) relray, effects off"] + cells(st("b")) + [""])
        rows.append(["(c) relray, full"] + cells(st("c")) + [""])
        rows.append(["(c) relray, full, 2 threads (wall time)"] + cells(st("c2")) + [""])
        ca1, ca16, cb = st("c_over_a1"), st("c_over_a16"), st("time_c_over_b")
        t1 = t16 = tb = ""
        if spp == 16:
            duck = ca1.get(3)
            if duck and duck.med is not None:
                t1 = (f"item 4: Duck within 1.5x of single-ray Embree (c/a1 >= 0.667): "
                      f"{verdict(duck.med >= 1 / 1.5)} ({duck.med:.2f})")
            m = [ca16[s].med for s in (0, 2) if s in ca16]
            if len(m) == 2:
                t16 = (f"item 4: >= 0.75 on default and fig. 7 (stretch 0.85): "
                       f"{verdict(min(m) >= 0.75, min(m) >= 0.85)} ({m[0]:.2f}, {m[1]:.2f})")
        m = [cb[s].med for s in (0, 1) if s in cb]
        if len(m) == 2:
            tb = (f"item 3: <= 1.10 on default and 1M triangles: {verdict(max(m) <= 1.10)} "
                  f"({m[0]:.3f}, {m[1]:.3f})")
        rows.append(["c/a1: relray full's rays/s over single-ray Embree's, paired"] + cells(ca1) + [t1])
        rows.append(["c/a16: relray full's rays/s over 16-packet Embree's, paired"] + cells(ca16) + [t16])
        rows.append(["time c/b: relray full's CPU per frame over effects off's, paired"] +
                    cells(cb, "{:.3f}") + [tb])
        same = all(b["same_rays"] == 1 for runs in g.values() for b in runs)
        if not same:
            rows.append(["**the baseline's rays differ from relray's (same_rays 0): the ratios are void**"] +
                        [str(int(g[sid][0]["same_rays"])) if sid in g else "" for sid, _ in SCENES] + [""])
    return rows


def trace_rows(runs, smoke=False):
    rows = []
    blank = [""] * (len(SCENES) - 1)
    row = lambda label, value, target="": rows.append([label, value] + blank + [target])
    mr = lambda name, key="items_per_second": Stat(b[key] / 1e6 for b in runs[name])
    e = runs["BM_TraceBaselineEmbree/1"][0]
    n = int(e["items_per_second"] * e["real_time"] / 1e3 + 0.5)
    a1, a16, b = mr("BM_TraceBaselineEmbree/1"), mr("BM_TraceBaselineEmbree/16"), mr("BM_TraceAnswers")
    c1, c2 = mr("BM_TraceCli/1/0"), mr("BM_TraceCli/2/0")
    setup = statistics.median(x["cpu_s"] for x in runs["BM_TraceCli/1/1"])
    c2cpu = statistics.median(x["cpu_s"] for x in runs["BM_TraceCli/2/0"])
    rows.append([f"**`relray trace`, default scene: {n} rays from its eye over the sphere "
                 f"({int(e['shadow'])} shadow rays); M rays/s**"] + [""] * (len(SCENES) + 1))
    row("(a1) Embree alone, the same rays, one at a time, 1 thread", a1.fmt("{:.3f}"))
    row("(a16) Embree alone, the same rays, packets of 16, 1 thread", a16.fmt("{:.3f}"))
    row(f"(b) relray's answers (RayTracer::answer), 1 thread; b/a1 {b.med / a1.med:.3f}", b.fmt("{:.3f}"))
    row(f"(c) `relray trace` whole (read, answer, write; set-up included), 1 thread, per second of CPU; "
        f"c/a1 {c1.med / a1.med:.3f}", c1.fmt("{:.3f}"))
    nos = n / (n / (c1.med * 1e6) - setup) / 1e6
    row(f"(c) the same without its set-up ({setup * 1e3:.0f} ms of CPU: a list of one ray); c/a1 "
        f"{nos / a1.med:.3f}", f"{nos:.3f}")
    row("(c) `relray trace` whole, 2 threads, per second of wall time", c2.fmt("{:.3f}"),
        f"item 6: >= 1.0 on 2 threads: {verdict(c2.med >= 1.0)} ({c2.med:.3f})")
    row("(c) the same, per second of process CPU (both threads)", f"{n / c2cpu / 1e6:.3f}")
    names = sorted((k for k in runs if k.startswith("BM_RenderThenWrite1080p")),
                   key=lambda k: (not k.startswith("BM_RenderThenWrite1080p/-1"), k))
    if names:
        res = "64x36 (smoke)" if smoke else "1920x1080"
        rows.append([f"**the EXR write of a {res} 1-spp render of the default scene (its 6 channels): "
                     f"its share of render + write CPU**"] + [""] * (len(SCENES) + 1))
    for name in names:
        rs = runs[name]
        med = lambda key: statistics.median(x[key] for x in rs)
        share = Stat(100 * x["write_share"] for x in rs)
        target = ""
        label = rs[0].get("label", name)
        if name.startswith("BM_RenderThenWrite1080p/-1"):
            target = (f"item 5: <= 15 % at the default compression: {verdict(share.med <= 15)} "
                      f"({share.med:.1f} %)")
            label += f"; wall-time share {100 * med('write_wall_share'):.1f} %"
        row(f"{label} (write {med('write_cpu_s') * 1e3:.0f} ms, render {med('render_cpu_s') * 1e3:.0f} ms "
            f"of CPU; {med('size_MiB'):.2f} MiB), %", share.fmt("{:.1f}"), target)
    return rows


def markdown(rows):
    head = ["measurement"] + [name for _, name in SCENES] + ["target (issue 26)"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def now():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def preamble(reps, load0, load1, seconds, groups, when):
    pw = next(iter(groups.values()))[0]["packet_width"] if groups else 0
    return [
        f"Run from {when} on {commit()}: machine {machine()}; load average (1, 5, 15 minutes) "
        f"{load0[0]:.2f}, {load0[1]:.2f}, {load0[2]:.2f} before and {load1[0]:.2f}, {load1[1]:.2f}, "
        f"{load1[2]:.2f} after; {reps} repetitions, each cell their median (range in brackets); "
        f"`tools/bench.py --all` took {seconds / 60:.1f} minutes. relray's Embree packets: "
        f"{int(pw)} wide. Scenes without AOVs (`output.aovs=[]`); the 1M-triangle scene is the "
        "default one with a 1M-triangle sheet behind its sphere (bench/speed_bench.cpp).",
        "",
    ]


def write_doc(lines):
    with open(DOC) as f:
        text = f.read()
    block = BEGIN + "\n\n" + "\n".join(lines) + "\n\n" + END
    if BEGIN in text and END in text:
        i, j = text.index(BEGIN), text.index(END) + len(END)
        text = text[:i] + block + text[j:]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(DOC, "w") as f:
        f.write(text)


def all_mode(exe, reps, write, smoke=False):
    env = dict(os.environ, RELRAY_BENCH_SMOKE="1") if smoke else None
    t0, when = time.monotonic(), now()
    load0 = os.getloadavg()
    groups = speed_runs(exe, reps, env)
    trace = trace_runs(exe, reps, env)
    load1 = os.getloadavg()
    lines = preamble(reps, load0, load1, time.monotonic() - t0, groups, when) + markdown(
        speed_rows(groups) + trace_rows(trace, smoke))
    print("\n".join(lines))
    if write:
        write_doc(lines)
        print(f"\n(written to {os.path.relpath(DOC)})")
    same = all(b["same_rays"] == 1 for runs in groups.values() for b in runs)
    if not same:
        print("the baseline's rays differ from relray's: same_rays 0", file=sys.stderr)
    return same


def mesh_load(exe, reps):
    # Issue 10 point 5: loading the 1M-triangle inline mesh scene (bench/mesh_load_bench.cpp).
    runs = {}
    for name, b in run(exe, "BM_InlineMeshLoad", reps).items():
        runs[name.split("/")[1]] = b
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
    with tempfile.TemporaryDirectory() as d:
        v = child([cli, "--version"])
        one = child([cli, "render", os.path.join(ROOT, "scenes", "default.json"), "--set",
                     "camera.resolution=[1,1]", "--spp", "1", "--set", "output.aovs=[]", "-o",
                     os.path.join(d, "one.exr")])
    print(f"start-up: relray --version {v[0]:.0f} ms CPU ({v[1]:.0f} ms wall); 1-pixel render "
          f"{one[0]:.0f} ms CPU ({one[1]:.0f} ms wall) (medians of {reps})")


def micro(exe, reps):
    out = subprocess.run([exe, "--benchmark_filter=-BM_Speed|BM_InlineMeshLoad|BM_Trace|BM_RenderThenWrite",
                          "--benchmark_format=json", f"--benchmark_repetitions={reps}",
                          "--benchmark_report_aggregates_only=true"],
                         check=True, capture_output=True, text=True).stdout
    rows, counters, sequences = {}, {}, {}
    for b in json.loads(out)["benchmarks"]:
        # (one repetition: Google Benchmark reports no aggregates, so the run itself)
        if b.get("aggregate_name") != "median" and not (str(reps) == "1" and b.get("run_type") == "iteration"):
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
        print(f"{name:40s} {ns:18.1f} {ratio}" if ns else f"{name:40s} {'(no items)':>18s}")
    print("baseline: BM_BaselineEmbreePrimary = one Embree closest-hit query per primary ray, no shading")
    for name, (ratio, over) in counters.items():
        print(f"{name}: frames 2..10, whole frame / frame 1's tile loop = {ratio:.2f} (median); "
              f"time outside the tile loop {over:.3f} ms per frame")
    for name, (ratio, seq, loops, wall) in sequences.items():
        print(f"{name}: 100-frame sequence (set-up, EXR writes) / 100 x one frame = {ratio:.3f} in CPU time "
              f"(median; {seq:.2f} s vs {loops:.2f} s; target <= 1.1), {wall:.3f} in wall time")


def main(argv):
    flags = {a for a in argv if a.startswith("--")}
    pos = [a for a in argv if not a.startswith("--")]
    exe = pos[0] if pos else "build/bench/relray_bench"
    reps = pos[1] if len(pos) > 1 else ("3" if "--all" in flags else "5")
    if "--smoke" in flags:
        return 0 if all_mode(exe, "1", False, smoke=True) else 1
    if "--all" in flags:
        return 0 if all_mode(exe, reps, "--no-write" not in flags) else 1
    if "--speed" in flags:
        t0, load0, when = time.monotonic(), os.getloadavg(), now()
        groups = speed_runs(exe, reps)
        lines = preamble(reps, load0, os.getloadavg(), time.monotonic() - t0, groups, when)
        print("\n".join(lines[:1] + [""] + markdown(speed_rows(groups))).replace("--all` took", "--speed` took"))
        print()
        startup(reps, pos[2] if len(pos) > 2 else "build/relray")
        mesh_load(exe, reps)
        return 0
    if "--trace" in flags:
        t0, load0 = time.monotonic(), os.getloadavg()
        runs = trace_runs(exe, reps)
        print(f"Machine {machine()}; load average {load0[0]:.2f} before, {os.getloadavg()[0]:.2f} after "
              f"(1-minute); {reps} repetitions, interleaved, medians (ranges in brackets); "
              f"{(time.monotonic() - t0) / 60:.1f} minutes.\n")
        print("\n".join(markdown(trace_rows(runs))))
        return 0
    micro(exe, reps)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
