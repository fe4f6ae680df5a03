"""Forward map from Python against the same C++ batch, in one run (benchmarks/README.md "Python").

Workload as bench_kernel's forward_deg3_double: a degree-3 lattice on a general frame (rotated, sheared, unequal
edges) whose interior control points moved by up to 8% of a cell, 1M uniformly random points in its box. Both
timings use the same pre-touched input and output arrays (first-touch page faults would otherwise dominate):
  python  stack.map(points, out=out), timed around the Python call;
  c++     the kernel's DeformationStack::map on the same buffers, timed in C++ inside the module (ffd._time_map);
and, with --bench-kernel build/bin/bench_kernel, that binary's forward_deg3_double on its own lattice.
Rates are points/s, best of --repeats rounds (one call of each per round). FFD_SIMD=avx2|sse4|scalar forces a lower SIMD target (docs/simd.md).

    PYTHONPATH=build/python python3 benchmarks/python/bench_map.py [--points 1000000] [--bench-kernel build/bin/bench_kernel]
"""
import argparse
import json
import subprocess
import time

import numpy as np

import ffd


def bench_stack(rng):
    # A general frame: a rotation, shear of up to 0.4 and edges of 1 to 3 (bench_kernel's random_frame options).
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    shear = np.eye(3) + np.triu(rng.uniform(-0.4, 0.4, size=(3, 3)), 1)
    axes = (q @ shear @ np.diag(rng.uniform(1.0, 3.0, size=3))).T  # rows S, T, U
    s = ffd.Stack()
    s.add_lattice(degree=(3, 3, 3), origin=rng.uniform(-1, 1, size=3).tolist(), axes=axes)
    P = s.control_points()
    free = s.free_points()  # one rest layer per face: the interior
    cell = axes / 3.0
    P[free] += rng.uniform(-0.08, 0.08, size=(len(free), 3)) @ cell
    s.set_control_points(P)
    return s, axes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--bench-kernel", help="path of bench_kernel, to run its forward_deg3_double too")
    a = ap.parse_args()
    rng = np.random.default_rng(20240601)
    stack, axes = bench_stack(rng)
    origin = np.array(stack.stages[0]["origin"])
    x = origin + rng.uniform(0.0, 1.0, size=(a.points, 3)) @ axes
    out = np.zeros_like(x)  # written once: its pages are resident before timing
    stack.map(x, out=out)
    # Interleaved, one call of each per round, best of the rounds: on a shared machine both sides then see the
    # same quiet moments.
    py_best = cpp_best = float("inf")
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        stack.map(x, out=out)
        py_best = min(py_best, time.perf_counter() - t0)
        cpp_best = min(cpp_best, ffd._time_map(stack, x, out, 1))
    print("simd target      %s (supported: %s)" % (ffd.simd_target(), ", ".join(ffd.supported_simd_targets())))
    print("points           %d, degree 3 3 3, general frame" % a.points)
    print("python map       %.3e points/s (%.2f ms)" % (a.points / py_best, 1e3 * py_best))
    print("c++ batch        %.3e points/s (%.2f ms), same buffers" % (a.points / cpp_best, 1e3 * cpp_best))
    print("python / c++     %.3f of the C++ rate (target: within 1.2x, i.e. >= 0.833)" % (cpp_best / py_best))
    if a.bench_kernel:
        r = subprocess.run([a.bench_kernel, "--benchmark_filter=^forward_deg3_double/real_time$", "--benchmark_format=json",
                            "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"],
                           capture_output=True, text=True, check=True)
        rows = [b for b in json.loads(r.stdout)["benchmarks"] if b.get("aggregate_name") == "median"]
        rate = rows[0]["items_per_second"]
        print("bench_kernel     %.3e points/s (forward_deg3_double, median of 3; its own random lattice and points)" % rate)


if __name__ == "__main__":
    main()
