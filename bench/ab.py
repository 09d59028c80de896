#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Interleaved A/B of two builds' benchmark binaries: is B slower than A beyond noise?

Usage: bench/ab.py BUILD_A BUILD_B [ROUNDS] [BINARY:FILTER ...]
Runs each BINARY (bench/<binary> in each build) with its Google Benchmark FILTER, A then B, ROUNDS
times (default 4), so that a machine that warms or slows over the minutes affects both alike.
Each run repeats each benchmark 3 times; a benchmark's time is the median of its repetitions over
all rounds. Prints per benchmark A's and B's medians (real time), B / A, and the spread of A's own
runs (max / min of its per-round medians): a ratio within A's spread is noise.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

DEFAULT = ["pose_bench:Pose/(paper|closed_form|refined|refined_cov)/|Simulate/|Budget/refined/side:10",
           "calibrate_bench:Calibrate/p4pcal/(left13|fisheye29)|NextView/1000"]


def run(build, binary, pattern):
    """{benchmark name: [real times of its repetitions]} of one run."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as out:
        path = out.name
    try:
        subprocess.run([os.path.join(build, "bench", binary), "--benchmark_filter=" + pattern,
                        "--benchmark_repetitions=3", "--benchmark_out=" + path, "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL)
        times = {}
        for b in json.load(open(path))["benchmarks"]:
            if b.get("run_type") == "iteration":
                times.setdefault(b["run_name"], []).append(b["real_time"])
        return times
    finally:
        os.unlink(path)


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    rest = sys.argv[3:]
    rounds = int(rest.pop(0)) if rest and rest[0].isdigit() else 4
    pairs = [item.split(":", 1) for item in (rest or DEFAULT)]
    samples = {}  # (name, side) -> [per-round medians]
    for r in range(rounds):
        for binary, pattern in pairs:
            for side, build in (("A", a), ("B", b)):
                for name, times in run(build, binary, pattern).items():
                    samples.setdefault((name, side), []).append(statistics.median(times))
        print(f"round {r + 1} of {rounds} done", file=sys.stderr)
    names = sorted({name for name, _ in samples})
    print(f"{'benchmark':55s} {'A':>12s} {'B':>12s} {'B/A':>6s} {'A spread':>9s}")
    for name in names:
        ta, tb = statistics.median(samples[(name, "A")]), statistics.median(samples[(name, "B")])
        spread = max(samples[(name, "A")]) / min(samples[(name, "A")])
        print(f"{name:55s} {ta:12.4g} {tb:12.4g} {tb / ta:6.3f} {spread:9.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
