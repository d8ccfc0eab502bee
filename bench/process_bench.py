#!/usr/bin/env python3
"""Whole-process wall times of felis, start-up and file writing included (issue 14's goals).

Times `felis --version` (goal: median <= 10 ms) and `felis optimize sessions/paper.json
--iterations 500 -o TMP` against the scalar pagmo2 PSO of the same problem, bench/pagmo_baseline
(goal: felis >= 5x faster end to end). The two optimise commands run in turn, A B A B ..., after
warm-up runs that are not counted, and the speed-up is taken pair by pair, so a machine whose
speed drifts during the run moves both alike. Prints median, min and max of each; quote the median.

Usage: bench/process_bench.py [--build DIR] [--felis PATH] [--baseline PATH] [--runs N]
                              [--version-runs N] [--warmup N]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run_once(command):
    """Wall seconds from start to reaping of one run; output discarded."""
    with tempfile.TemporaryFile() as errors:
        start = time.perf_counter()
        child = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                 stderr=errors)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        code = os.waitstatus_to_exitcode(status)
        if code != 0:
            errors.seek(0)
            message = errors.read().decode(errors="replace")
            sys.exit(f"process_bench: `{' '.join(command)}` exited with {code}:\n{message}")
    return wall


def peak_rss(command):
    """The peak RSS of one more run, as "5.3 MB": measured by GNU time, which starts the command
    from its own small process. (The rusage of a child of this script would count the Python
    image the child was forked from until its exec: 15 MB for felis --version.)"""
    if not os.access("/usr/bin/time", os.X_OK):
        return "n/a (no /usr/bin/time)"
    with tempfile.NamedTemporaryFile(mode="r") as report:
        subprocess.run(["/usr/bin/time", "-f", "%M", "-o", report.name] + command,
                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        return f"{int(report.read().split()[-1]) / 1024.0:.1f} MB"


def spread(values, unit_scale, unit):
    return (f"median {statistics.median(values) * unit_scale:8.1f} {unit}   "
            f"min {min(values) * unit_scale:8.1f}   max {max(values) * unit_scale:8.1f}")


def result_line(command):
    """The line of one run's output that reports J."""
    out = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    lines = [line for line in out.stdout.splitlines() if "J = " in line]
    return lines[0].strip() if lines else "(no J in the output)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default=os.path.join(ROOT, "build"),
                        help="the CMake build folder (default: build/ in the repository)")
    parser.add_argument("--felis", help="the felis executable (default: BUILD/app/felis)")
    parser.add_argument("--baseline",
                        help="the baseline executable (default: BUILD/bench/pagmo_baseline)")
    parser.add_argument("--runs", type=int, default=10, help="optimise pairs timed (default 10)")
    parser.add_argument("--version-runs", type=int, default=30,
                        help="runs of felis --version timed (default 30)")
    parser.add_argument("--warmup", type=int, default=2, help="untimed runs first (default 2)")
    args = parser.parse_args()
    if args.runs < 1 or args.version_runs < 1 or args.warmup < 0:
        parser.error("--runs and --version-runs must be >= 1, --warmup >= 0")

    felis = args.felis or os.path.join(args.build, "app", "felis")
    baseline = args.baseline or os.path.join(args.build, "bench", "pagmo_baseline")
    session = os.path.join(ROOT, "sessions", "paper.json")
    if not os.access(felis, os.X_OK):
        parser.error(f"no felis executable at {felis}: build first, or give --build")

    version = [felis, "--version"]
    for _ in range(args.warmup):
        run_once(version)
    walls = [run_once(version) for _ in range(args.version_runs)]
    print(f"felis --version, {args.version_runs} runs:")
    print(f"  wall {spread(walls, 1e3, 'ms')}   peak RSS {peak_rss(version)}")

    with tempfile.TemporaryDirectory(prefix="felis-bench-") as scratch:
        optimise = [felis, "optimize", session, "--iterations", "500", "-o",
                    os.path.join(scratch, "paper.json")]
        have_baseline = os.access(baseline, os.X_OK)
        if not have_baseline:
            print(f"\nno {baseline} (pagmo2 not found when configuring: install libpagmo-dev and "
                  "reconfigure): felis optimize is timed alone")
        commands = [optimise] + ([[baseline, "1"]] if have_baseline else [])
        for _ in range(args.warmup):
            for command in commands:
                run_once(command)
        results = [[] for _ in commands]
        for _ in range(args.runs):
            for command, result in zip(commands, results):
                result.append(run_once(command))
        print(f"\nfelis optimize sessions/paper.json --iterations 500 -o TMP, {args.runs} runs:")
        print(f"  wall {spread(results[0], 1e3, 'ms')}   peak RSS {peak_rss(optimise)}")
        print(f"  {result_line(optimise)} (seed 1)")
        if have_baseline:
            print(f"pagmo_baseline 1 (pagmo2 pso, scalar, same problem), {args.runs} runs, "
                  "interleaved:")
            print(f"  wall {spread(results[1], 1e3, 'ms')}   "
                  f"peak RSS {peak_rss([baseline, '1'])}")
            print(f"  {result_line([baseline, '1'])}")
            ratios = [b / a for a, b in zip(results[0], results[1])]
            print(f"speed-up, baseline / felis per pair: median {statistics.median(ratios):.2f}x   "
                  f"min {min(ratios):.2f}x   max {max(ratios):.2f}x")


if __name__ == "__main__":
    main()
