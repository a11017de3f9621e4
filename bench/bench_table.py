#!/usr/bin/python3
"""Markdown table of densus_bench medians (Google Benchmark JSON with --benchmark_repetitions).
  bench/bench_table.py densus_bench.json
"""
import json
import sys

runs = json.load(open(sys.argv[1]))["benchmarks"]
med = [r for r in runs if r.get("aggregate_name", "median") == "median"]
rate = {}
print("| benchmark | N | threads | ms/step (median) | particle-steps/s | 2-thread speed-up | top shares |")
print("|---|---|---|---|---|---|---|")
for r in med:
    name = r["run_name"].split("/")[0]
    threads = int(r["run_name"].split("/")[2])
    N = int(r["N"])
    ps = r["particle_steps_per_s"]
    rate[(name, N, threads)] = ps
    shares = sorted(((k[6:], v) for k, v in r.items() if k.startswith("share_")), key=lambda kv: -kv[1])[:3]
    sp = ps / rate[(name, N, 1)] if threads == 2 and (name, N, 1) in rate else None
    print(f"| {name} | {N} | {threads} | {r['real_time']:.3f} | {ps:.3g} | {'' if sp is None else f'{sp:.2f}'} | "
          + ", ".join(f"{k} {100 * v:.0f} %" for k, v in shares) + " |")
