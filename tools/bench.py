#!/usr/bin/env python3
"""Runs the relray benchmark target and prints per-item costs and ratios of medians
against the baseline measured in the same run (raw Embree tracing of the same primary
rays). Usage: tools/bench.py [build/bench/relray_bench] [repetitions]"""
import json
import subprocess
import sys

exe = sys.argv[1] if len(sys.argv) > 1 else "build/bench/relray_bench"
reps = sys.argv[2] if len(sys.argv) > 2 else "5"
out = subprocess.run([exe, "--benchmark_format=json", f"--benchmark_repetitions={reps}",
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
