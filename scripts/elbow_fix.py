#!/usr/bin/env python3
"""The seed's "shape blending to fix skinning", measured (README "Skinning and its artifact").

Builds the elbow bar (6 x 1 x 1, 53,248 triangles), finds the corrective lattice at 90 degrees with
`ffd lattice preserve-volume` on the LBS-skinned bar, stacks a shape_by_example stage (examples at 0 and 90 degrees)
before the skin stage, and prints the table of exact volumes (`ffd mass`) and verdicts (`ffd check --solid`) for
LBS, DQS and LBS with the corrective shape, two ways: pseudo-examples at 30 and 60 degrees with weights 1 - cos(theta)
(the loss's shape), and pseudo-examples at 30, 45 and 60 degrees whose weights are solved (secant) so the volume there
is the bar's. With --render DIR it writes the two pictures of the README (LBS and LBS + corrective at 90 degrees).

Usage: scripts/elbow_fix.py [--ffd build/bin/ffd] [--work DIR] [--render DIR]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def bar_off(path, n=(192, 32, 32), lo=(-3, -0.5, -0.5), hi=(3, 0.5, 0.5)):
    ids, tris = {}, []

    def vid(p):
        key = tuple(round(c, 12) for c in p)
        if key not in ids:
            ids[key] = len(ids)
        return ids[key]

    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            for i in range(n[u]):
                for j in range(n[v]):
                    quad = []
                    for a, b in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = hi[axis] if side else lo[axis]
                        p[u] = lo[u] + (hi[u] - lo[u]) * a / n[u]
                        p[v] = lo[v] + (hi[v] - lo[v]) * b / n[v]
                        quad.append(vid(p))
                    if not side:
                        quad.reverse()
                    tris += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(ids), len(tris)))
        for p in sorted(ids, key=ids.get):
            f.write("%r %r %r\n" % p)
        for t in tris:
            f.write("3 %d %d %d\n" % t)


def skin(method, theta):
    bone = lambda name, angle: {"name": name, "rotation_degrees": angle, "axis": [0, 0, 1], "pivot": [0, 0, 0],
                                "translation": [0, 0, 0]}
    return {"type": "skin", "name": "elbow", "method": method, "bones": [bone("upper", 0), bone("lower", theta)],
            "weights": {"type": "axis", "origin": [0, 0, 0], "axis": [1, 0, 0], "range": [-1, 1], "profile": "linear"}}


def corrective_rest():
    return {"type": "bernstein", "name": "corrective", "origin": [-0.99, -1.5, -1.5],
            "axes": [[1.98, 0, 0], [0, 3, 0], [0, 0, 3]], "degree": [3, 4, 4], "displacements": [[0, 0, 0]] * 100}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ffd", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "ffd"))
    ap.add_argument("--work", default=None)
    ap.add_argument("--render", default=None)
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="elbow_fix.")
    os.makedirs(work, exist_ok=True)
    ffd = args.ffd

    def run(*a):
        r = subprocess.run([ffd] + list(a), capture_output=True, text=True)
        return r.returncode, r.stdout, r.stderr

    def write(name, stages):
        path = os.path.join(work, name)
        with open(path, "w") as f:
            json.dump({"format": "ffd-stack", "version": 1, "units": "mm", "stages": stages}, f, indent=1)
        return path

    def mass(stack):
        code, out, err = run("mass", bar, "--stack", stack, "--json")
        return json.loads(out)["volume"] if code == 0 else None

    def verdict(stack):
        code, out, err = run("check", stack, "--solid", bar, "--json")
        rep = json.loads(out)
        return rep["verdict"], [s.get("rule", "") for s in rep.get("stages", [])]

    bar = os.path.join(work, "bar.off")
    bar_off(bar)
    fixed = os.path.join(work, "fixed90.json")
    code, out, err = run("lattice", "preserve-volume", write("start.json", [corrective_rest(), skin("linear", 90)]), bar,
                         "--stage", "0", "--target", "6", "-o", fixed, "--json")
    if code != 0:
        sys.exit("preserve-volume failed: " + err)
    report = json.loads(out)
    print("preserve-volume: %d free points, change %.6g, volume %.16g -> %.16g in %d passes, path %s"
          % (report["free_points"] if "free_points" in report else 18, report.get("change_norm", float("nan")),
             report["volume_before"], report["volume_after"], report.get("volume_steps", 0),
             report.get("path", {}).get("verdict")), file=sys.stderr)
    example90 = json.load(open(fixed))["stages"][0]["control_points"]

    def sbe(at, pseudo):
        s = dict(corrective_rest())
        del s["displacements"]
        s.update({"type": "shape_by_example", "name": "elbow_fix", "parameters": ["bend"],
                  "examples": [{"name": "straight", "at": [0.0], "displacements": [[0, 0, 0]] * 100},
                               {"name": "bent 90", "at": [90.0], "control_points": example90}],
                  "pseudo_examples": [{"at": [t], "weights": [1 - w, w]} for t, w in pseudo],
                  "at": [float(at)], "parameter_box": [[0, 90]]})
        return s

    guess = [(t, 1 - math.cos(math.radians(t))) for t in (30.0, 60.0)]
    # Pseudo weights solved so the volume at 30, 45 and 60 degrees is 6: the lattice of weight w at `at` = 90 w.
    solved = []
    for t in (30.0, 45.0, 60.0):
        f = lambda w: mass(write("solve.json", [sbe(90.0 * w, []), skin("linear", t)])) - 6.0
        w0, w1 = 1 - math.cos(math.radians(t)), 1.05 * (1 - math.cos(math.radians(t)))
        f0, f1 = f(w0), f(w1)
        for _ in range(8):
            if abs(f1) < 1e-13 or f1 == f0:
                break
            w0, f0, w1 = w1, f1, w1 - f1 * (w1 - w0) / (f1 - f0)
            f1 = f(w1)
        solved.append((t, w1))
    print("solved pseudo weights: " + ", ".join("%g: %.6f" % p for p in solved), file=sys.stderr)

    print("| bend | LBS volume | DQS volume | LBS + corrective, pseudo 1 − cos θ | LBS + corrective, pseudo solved | "
          "verdict (LBS + corrective) |")
    print("|---:|---:|---:|---:|---:|---|")
    for theta in (0, 15, 30, 45, 60, 75, 90):
        v_lbs = mass(write("lbs.json", [skin("linear", theta)]))
        v_dqs = mass(write("dqs.json", [skin("dual_quaternion", theta)]))
        fix_a = write("fix_a.json", [sbe(theta, guess), skin("linear", theta)])
        fix_b = write("fix_b.json", [sbe(theta, solved), skin("linear", theta)])
        v_a, v_b = mass(fix_a), mass(fix_b)
        va, rules = verdict(fix_b)
        _, _ = verdict(fix_a)
        cell = lambda v: "%.12f (%+.1e)" % (v, v - 6) if v is not None else "refused"
        print("| %d° | %s | %s | %s | %s | %s (%s) |" % (theta, cell(v_lbs), cell(v_dqs), cell(v_a), cell(v_b), va,
                                                        ", ".join(rules)))
    if args.render:
        os.makedirs(args.render, exist_ok=True)
        for name, stack in (("elbow_lbs90.png", write("r_lbs.json", [skin("linear", 90)])),
                            ("elbow_fix90.png", write("r_fix.json", [sbe(90, solved), skin("linear", 90)]))):
            code, out, err = run("render", bar, "--stack", stack, "-o", os.path.join(args.render, name), "--size", "480",
                                 "270")
            print(out.strip() or err.strip(), file=sys.stderr)


if __name__ == "__main__":
    main()
