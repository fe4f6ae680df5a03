#!/usr/bin/env python3
"""The warp sweep of docs/warp-refinement.md: certified local edits of the real mesh fixtures must warp.

For each fixture, tricubic local lattices at several positions cutting the part, with interior control points
moved by 0.5-30% of a cell. Every edit that `ffd check --solid` certifies valid is warped to a binary STL (the
float32 output path); the edit passes when `ffd warp` succeeds (its own CGAL checks: closed, 2-manifold,
outward, no self-intersections, no degenerate triangles) within the time budget. Prints one table row per
edit (edit, fixture, lattice, move, result, triangles, seconds, peak RSS) and a summary; exits 1 when an edit
fails or breaks the budget.

usage: scripts/warp_sweep.py [--ffd build/bin/ffd] [--budget-seconds 5] [--budget-mb 300] [--quick]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data", "mesh")
# The real exports (OpenSCAD, FreeCAD) of tests/data/mesh.
FIXTURES = ["bracket.off", "freecad_part.off", "rounded_bin.stl", "holdout_bracket.off"]
# Lattice box centres, as fractions of the fixture's bounding box: corners, edges and the middle, each box
# cutting the part (its half size is BOX_HALF of the part's extent per axis).
CENTRES = [(0.5, 0.5, 0.5), (1.0, 1.0, 0.5), (0.0, 0.5, 0.0), (0.75, 0.25, 1.0), (0.3, 0.8, 0.3)]
BOX_HALF = 0.3
DEGREE = 3
# Moves in fractions of a cell (box size / DEGREE along each axis), from barely visible to large.
FRACTIONS = [0.005, 0.05, 0.15, 0.30]
# Which interior control points move: one, a pair along x, all eight.
SELECTIONS = {"one": [(1, 1, 1)], "pair": [(1, 1, 1), (2, 1, 1)],
              "all8": [(i, j, k) for i in (1, 2) for j in (1, 2) for k in (1, 2)]}
DIRECTIONS = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0.577, 0.577, 0.577), (1, 1, 0)]


def bounds(path):
    """Bounding box of an OFF or STL fixture, read through `ffd lattice fit` (margin 1e-9: the box itself)."""
    out = subprocess.run([ARGS.ffd, "lattice", "fit", path, "--degree", "1", "1", "1", "--margin", "1e-9"],
                         check=True, capture_output=True, text=True).stdout
    st = json.loads(out)["stages"][0]
    lo = st["origin"]
    hi = [lo[c] + st["axes"][c][c] for c in range(3)]
    return lo, hi


def stack(lo, hi, moves):
    n = DEGREE + 1
    disp = [[0.0, 0.0, 0.0] for _ in range(n ** 3)]
    for (i, j, k), d in moves:
        disp[(i * n + j) * n + k] = list(d)
    return {"format": "ffd-stack", "version": 1, "units": "mm",
            "stages": [{"type": "bernstein", "name": "sweep", "origin": lo,
                        "axes": [[hi[0] - lo[0], 0, 0], [0, hi[1] - lo[1], 0], [0, 0, hi[2] - lo[2]]],
                        "degree": [DEGREE] * 3, "displacements": disp}]}


def timed(cmd, timeout):
    """(exit code, stdout+stderr, seconds, peak RSS in MB or None); exit None on timeout."""
    time_bin = "/usr/bin/time"
    use_time = os.access(time_bin, os.X_OK)
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        full = ([time_bin, "-f", "%M", "-o", tf.name] if use_time else []) + cmd
        t0 = time.monotonic()
        try:
            p = subprocess.run(full, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return None, "", time.monotonic() - t0, None
        secs = time.monotonic() - t0
        rss = None
        if use_time:
            m = re.findall(r"^(\d+)\s*$", tf.read(), re.M)
            rss = int(m[-1]) / 1024.0 if m else None
        return p.returncode, p.stdout + p.stderr, secs, rss


def main():
    edits = []
    for fixture in FIXTURES:
        path = os.path.join(DATA, fixture)
        lo, hi = bounds(path)
        ext = [hi[c] - lo[c] for c in range(3)]
        for ci, centre in enumerate(CENTRES):
            c = [lo[a] + centre[a] * ext[a] for a in range(3)]
            blo = [c[a] - BOX_HALF * ext[a] for a in range(3)]
            bhi = [c[a] + BOX_HALF * ext[a] for a in range(3)]
            cell = [(bhi[a] - blo[a]) / DEGREE for a in range(3)]
            for si, (sname, pts) in enumerate(SELECTIONS.items()):
                for fi, frac in enumerate(FRACTIONS):
                    d = DIRECTIONS[(ci + si + fi) % len(DIRECTIONS)]
                    norm = sum(x * x for x in d) ** 0.5
                    move = [frac * cell[a] * d[a] / norm for a in range(3)]
                    edits.append((fixture, path, ci, blo, bhi, sname, [(p, move) for p in pts], frac, d))
    if ARGS.quick:
        edits = edits[::8]
    tmp = tempfile.mkdtemp(prefix="ffd_sweep_")
    rows, failures, certified = [], 0, 0
    worst_s, worst_mb = 0.0, 0.0
    print("| edit | fixture | box centre | points | move (cell) | certified | result | triangles | s | MB |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, (fixture, path, ci, blo, bhi, sname, moves, frac, d) in enumerate(edits):
        sp = os.path.join(tmp, "s%d.json" % n)
        with open(sp, "w") as f:
            json.dump(stack(blo, bhi, moves), f)
        chk = subprocess.run([ARGS.ffd, "check", sp, "--solid", path, "--json"], capture_output=True, text=True)
        verdict = json.loads(chk.stdout)["verdict"] if chk.returncode in (0, 3) and chk.stdout else "error"
        dtext = "%s%.3g" % ("xyz"[d.index(max(d))] if d.count(0) == 2 else "d", frac)
        if verdict != "valid":
            print("| %d | %s | %s | %s | %s | %s | skipped | | | |" % (n, fixture, CENTRES[ci], sname, dtext, verdict))
            continue
        certified += 1
        out = os.path.join(tmp, "o%d.stl" % n)
        code, text, secs, rss = timed([ARGS.ffd, "warp", path, out, "--stack", sp, "--json"], ARGS.timeout)
        tris = ""
        if code == 0:
            tris = str(json.loads(text[:text.rindex("}") + 1])["triangles_out"])
            result = "pass"
        elif code is None:
            result = "FAIL: no result within %g s" % ARGS.timeout
        else:
            msg = text.strip().splitlines()[-1] if text.strip() else "exit %d" % code
            result = "FAIL (exit %d): %s" % (code, msg[:140])
        over = secs > ARGS.budget_seconds or (rss is not None and rss > ARGS.budget_mb)
        if result != "pass" or over:
            failures += 1
            if result == "pass":
                result = "FAIL: over budget"
        worst_s = max(worst_s, secs)
        worst_mb = max(worst_mb, rss or 0.0)
        print("| %d | %s | %s | %s | %s | valid | %s | %s | %.2f | %s |" % (
            n, fixture, CENTRES[ci], sname, dtext, result, tris, secs, "%.0f" % rss if rss else "?"))
        sys.stdout.flush()
        for p in (out,):
            if os.path.exists(p):
                os.remove(p)
    print()
    print("%d edits, %d certified valid, %d passed, %d failed; worst %.2f s, peak RSS %.0f MB (budget %g s, %g MB)" % (
        len(edits), certified, certified - failures, failures, worst_s, worst_mb, ARGS.budget_seconds, ARGS.budget_mb))
    return 1 if failures else 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ffd", default=os.path.join(ROOT, "build", "bin", "ffd"))
    ap.add_argument("--budget-seconds", type=float, default=5.0)
    ap.add_argument("--budget-mb", type=float, default=300.0)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds before a warp is stopped and counted failed")
    ap.add_argument("--quick", action="store_true", help="every 8th edit only")
    ARGS = ap.parse_args()
    sys.exit(main())
