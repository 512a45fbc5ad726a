#!/usr/bin/env python3
"""Summary of scripts/bench_feature_off.sh: DIR/round_<r>_<A|B>.json (Google Benchmark JSON).

Per build (A: ledger compiled in, off; B: compiled out) and benchmark: the median ns per
particle-step over every repetition of every round, with its spread (min-max and the
interquartile range), and B/A: the ratio of the medians, and the median and range of the
per-round ratios (each round ran A and B back to back, so a ratio within a round is what the
load drift disturbs least)."""
import json
import pathlib
import re
import statistics
import sys


def quartiles(v):
    v = sorted(v)
    q = statistics.quantiles(v, n=4) if len(v) > 1 else [v[0]] * 3
    return q[0], q[2]


def main(d):
    d = pathlib.Path(d)
    runs = {}  # (build, name) -> {round: [ns per particle-step]}
    cpu = {}  # (build, name) -> [CPU ns per particle-step]
    for f in sorted(d.glob("round_*_*.json")):
        m = re.match(r"round_(\d+)_([AB])\.json", f.name)
        r, build = int(m.group(1)), m.group(2)
        for b in json.loads(f.read_text())["benchmarks"]:
            if b.get("run_type") != "iteration":
                continue
            name = b["run_name"] + " " + b.get("label", "")
            runs.setdefault((build, name), {}).setdefault(r, []).append(b["ns_per_particle_step"])
            # The same from the calling thread's CPU time (one thread: the step's only one).
            scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
            n = int(re.search(r"n:(\d+)", b["run_name"]).group(1))
            cpu.setdefault((build, name), []).append(b["cpu_time"] * scale / n)
    names = sorted({n for _, n in runs})
    print("| benchmark | build | runs | median ns/particle-step | IQR | min-max | CPU ns, median |")
    print("|---|---|--:|--:|--:|--:|--:|")
    med = {}
    for n in names:
        for build in "AB":
            v = [x for rr in runs.get((build, n), {}).values() for x in rr]
            if not v:
                continue
            med[(build, n)] = statistics.median(v)
            lo, hi = quartiles(v)
            print(f"| {n} | {build} | {len(v)} | {med[(build, n)]:.2f} | {lo:.2f}-{hi:.2f} | "
                  f"{min(v):.2f}-{max(v):.2f} | {statistics.median(cpu[(build, n)]):.2f} |")
    print()
    print("| benchmark | B/A of the medians | per-round B/A: median | min-max | rounds |")
    print("|---|--:|--:|--:|--:|")
    for n in names:
        a, b = runs.get(("A", n), {}), runs.get(("B", n), {})
        rounds = sorted(set(a) & set(b))
        if not rounds:
            continue
        ratios = [statistics.median(b[r]) / statistics.median(a[r]) for r in rounds]
        print(f"| {n} | {med[('B', n)] / med[('A', n)]:.4f} | {statistics.median(ratios):.4f} | "
              f"{min(ratios):.4f}-{max(ratios):.4f} | {len(rounds)} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build-bench-noledger/ab")
