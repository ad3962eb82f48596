"""Timing (not a test): the NumPy reference sample (numpy_reference.py) against the crate, per
sample, for issue 23's target "`walk --dt 0.0001 --summary` ≥ 250× the NumPy reference per sample".

    target/peers-venv/bin/python tests/python/time_numpy_reference.py [--bin PATH] [--repeat 5]

NumPy: one `Walk.sample` call per instant (a Python loop, no vectorisation over samples) on the
default walk's instants t = i·0.001 s (3 401 samples), best of `--repeat` runs; also its two parts,
the program of motion (y, ẏ, ÿ) and the dynamics (M, h, Eq. 9, Eq. 6). Ours: the whole process
`impactless walk --dt 0.0001 --summary` (wall and CPU time, best of `--repeat`) divided by the
walk's rows (counted from its CSV), and the criterion figure of one f64 sample quoted from README.
"""

import argparse
import os
import pathlib
import re
import resource
import subprocess
import time

import numpy as np

from numpy_reference import Walk

ROOT = pathlib.Path(__file__).resolve().parents[2]
SUMMARY = ["walk", "--dt", "0.0001", "--summary"]


def numpy_per_sample(repeat, dt=0.001):
    walk = Walk()
    count = int(round(walk.end / dt)) + 1
    todo = [(i * dt, walk.phase_at(i * dt)) for i in range(count)]
    todo = [(phase, min(max(t - phase.start, 0.0), phase.duration)) for t, phase in todo]
    assert len(todo) >= 2000
    best = {"sample": np.inf, "sample_cpu": np.inf, "program": np.inf}
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        for phase, ts in todo:
            walk.sample_in(phase, ts)
        best["sample"] = min(best["sample"], time.perf_counter() - start)
        best["sample_cpu"] = min(best["sample_cpu"], time.process_time() - start_cpu)
        start = time.perf_counter()
        for phase, ts in todo:
            walk.state(phase, ts)
        best["program"] = min(best["program"], time.perf_counter() - start)
    best["dynamics"] = best["sample"] - best["program"]
    return {k: v / len(todo) * 1e6 for k, v in best.items()}, len(todo)


def ours_per_row(binary, repeat):
    csv = subprocess.run([binary, "walk", "--dt", "0.0001"], capture_output=True, check=True,
                         text=True).stdout
    rows = csv.count("\n") - 1
    wall = cpu = np.inf
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([binary, *SUMMARY], stdout=subprocess.DEVNULL, check=True)
        wall = min(wall, time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = min(cpu, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    return wall, cpu, rows


def criterion_figure():
    """README's criterion figure of one f64 sample (mid-SS, mid-DS), µs."""
    text = (ROOT / "README.md").read_text()
    found = re.search(r"one f64 sample mid-SS ([\d.]+) µs, mid-DS ([\d.]+) µs", text)
    return (float(found.group(1)), float(found.group(2))) if found else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default=os.environ.get(
        "IMPACTLESS_BIN", str(ROOT / "target" / "release" / "impactless")))
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; binary {args.bin}")
    wall, cpu, rows = ours_per_row(args.bin, args.repeat)
    numpy_us, samples = numpy_per_sample(args.repeat)
    wall_us, cpu_us = wall / rows * 1e6, cpu / rows * 1e6
    print(f"NumPy {np.__version__}: {numpy_us['sample']:.1f} µs a sample wall, "
          f"{numpy_us['sample_cpu']:.1f} CPU (program of motion {numpy_us['program']:.1f}, "
          f"dynamics {numpy_us['dynamics']:.1f}), best of {args.repeat} over {samples} samples")
    print(f"ours: `impactless {' '.join(SUMMARY)}` {wall * 1e3:.1f} ms wall, {cpu * 1e3:.1f} ms CPU "
          f"(best of {args.repeat}), {rows} rows: {wall_us:.3f} µs a row wall, {cpu_us:.3f} CPU")
    print(f"ratio NumPy / ours: {numpy_us['sample'] / wall_us:.0f}× (wall), "
          f"{numpy_us['sample_cpu'] / cpu_us:.0f}× (CPU); issue 23's target ≥ 250×")
    figure = criterion_figure()
    if figure:
        ss, ds = figure
        print(f"README's criterion f64 sample: mid-SS {ss} µs, mid-DS {ds} µs: NumPy / criterion "
              f"{numpy_us['sample'] / ss:.0f}×–{numpy_us['sample'] / ds:.0f}×")
    else:
        print("README's criterion f64 sample figure: not found")


if __name__ == "__main__":
    main()
