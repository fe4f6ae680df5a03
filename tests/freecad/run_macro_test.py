"""CTest driver of the FreeCAD macro test (tests/CMakeLists.txt): exit 77 (skipped) when freecadcmd is absent, else
runs tests/freecad/macro_test.py under freecadcmd and checks what it wrote:
- the warped mesh is a solid (isSolid), without non-manifolds or self-intersections (FreeCAD's own checks);
- affine stack: our exact volume is det(A) times the source tessellation's volume (to rounding), and that
  tessellation's volume is within its chordal bound (deflection x area) of det(A) times the closed-form volume;
  the centroid is A c + b within the same bound;
- every stack: FreeCAD's Volume of the warped mesh (and of the Part solid sewn from it) is within the warp's chordal
  bound (tolerance x area) of our exact volume.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
ROUNDING = 1e-11  # relative: sums over a few thousand triangles in double


def main():
    exe = shutil.which("freecadcmd")
    if exe is None:
        print("freecadcmd not found (Debian freecad-python3): skipped")
        return SKIP
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "result.json")
        env = dict(os.environ, FFD_FC_RESULT=out, HOME=d)
        r = subprocess.run([exe, os.path.join(here, "macro_test.py")], env=env, capture_output=True, text=True, timeout=900)
        if not os.path.exists(out):
            print(r.stdout, r.stderr)
            print("freecadcmd wrote no result (exit %d)" % r.returncode)
            return 1
        with open(out) as f:
            res = json.load(f)
    if res["error"]:
        print(res["error"])
        return 1
    print("\n".join(res["report_lines"]))
    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what)
        if not ok:
            failures.append(what)

    for c in res["cases"]:
        tag = "%s/%s" % (c["part"], c["stack"])
        check(c["is_solid"] and not c["non_manifolds"] and not c["self_intersections"],
              "%s: mesh isSolid %s, hasNonManifolds %s, hasSelfIntersections %s"
              % (tag, c["is_solid"], c["non_manifolds"], c["self_intersections"]))
        bound = c["tolerance"] * c["result_area"]
        diff = abs(c["freecad_volume"] - c["exact_volume"])
        check(diff <= bound, "%s: FreeCAD Volume %.12g vs exact %.12g: |diff| %.3g <= chordal bound %.3g"
              % (tag, c["freecad_volume"], c["exact_volume"], diff, bound))
        if c["stack"] == "affine":
            want = c["det_a"] * c["source_mesh_volume"]
            check(abs(c["exact_volume"] - want) <= ROUNDING * want,
                  "%s: exact %.15g = det(A) x tessellation volume %.15g" % (tag, c["exact_volume"], want))
            src_bound = c["det_a"] * c["deflection"] * c["source_area"]
            cf = c["closed_form_volume"]
            check(abs(c["exact_volume"] - cf) <= src_bound + ROUNDING * cf,
                  "%s: exact %.12g vs closed form det(A) V = %.12g within the tessellation's bound %.3g"
                  % (tag, c["exact_volume"], cf, src_bound))
            if c["part"] == "box":  # a box's tessellation is the box: the closed form holds to rounding
                check(abs(c["exact_volume"] - cf) <= ROUNDING * cf, "%s: exact = closed form to rounding" % tag)
            dc = max(abs(a - b) for a, b in zip(c["exact_centroid"], c["closed_form_centroid"]))
            check(dc <= c["deflection"] * 2 + 1e-9, "%s: centroid off the closed form A c + b by %.3g" % (tag, dc))
        if c["part_solid"]:
            d = abs(c["part_solid_volume"] - c["exact_volume"])
            check(d <= bound, "%s: Part solid Volume %.12g vs exact: |diff| %.3g <= chordal bound %.3g"
                  % (tag, c["part_solid_volume"], d, bound))
        else:
            print("note  %s: makeShapeFromMesh gave no Part solid" % tag)
    check(len(res["cases"]) == 4, "4 cases ran")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
