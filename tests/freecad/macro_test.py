"""Runs inside freecadcmd (tests/freecad/run_macro_test.py starts it): the FFDWarp macro's warp_object() on a Part
box and a Part cylinder with a hole, through an affine stack (closed-form volume and centroid) and a curved one.
Writes what it found to $FFD_FC_RESULT as JSON; the driver checks it (freecadcmd exits 0 even when a script
raises, so the result file is the verdict)."""
import importlib.machinery
import json
import math
import os
import sys
import tempfile
import traceback

result = {"cases": [], "error": None}
try:
    import FreeCAD
    import Part

    macro = importlib.machinery.SourceFileLoader("FFDWarp", os.environ["FFD_MACRO"]).load_module()
    import ffd
    import numpy as np

    tmp = tempfile.mkdtemp()

    def affine_stack(lo, hi, A, b, path):
        s = ffd.Stack()
        s.add_lattice(lo, hi, (1, 1, 1))
        s.set_control_points(s.control_points() @ np.asarray(A).T + b)  # F(x) = A x + b on the whole box
        s.save(path)
        return path

    def bulge_stack(lo, hi, path):
        s = ffd.Stack()
        s.add_lattice(lo, hi, (3, 3, 3))
        P = s.control_points()
        ext = np.asarray(hi) - np.asarray(lo)
        for i in (1, 2):
            for j in (1, 2):
                for k in (1, 2):
                    P[s.index(i, j, k)] += [0.08 * ext[0] * (1 if i == 2 else -1), 0.0, 0.1 * ext[2]]
        s.set_control_points(P)
        s.save(path)
        return path

    A = [[1.2, 0.1, 0.0], [0.0, 0.9, 0.15], [0.05, 0.0, 1.1]]
    b = [0.5, -0.25, 1.0]
    det_a = float(np.linalg.det(A))
    doc = FreeCAD.newDocument("ffdtest")
    lines = []
    parts = {
        # name: (shape, closed-form volume, closed-form centroid, lattice box)
        "box": (Part.makeBox(10, 6, 4), 240.0, [5.0, 3.0, 2.0], ((-1, -1, -1), (11, 7, 5))),
        "cylinder_with_hole": (
            Part.makeCylinder(5, 12).cut(Part.makeCylinder(2, 16, FreeCAD.Vector(0, 0, -2))),
            math.pi * (25 - 4) * 12, [0.0, 0.0, 6.0], ((-6, -6, -1), (6, 6, 13))),
    }
    deflection = 0.02
    for name, (shape, vol, centroid, (lo, hi)) in parts.items():
        obj = doc.addObject("Part::Feature", name)
        obj.Shape = shape
        doc.recompute()
        for kind, path in (("affine", affine_stack(lo, hi, A, b, os.path.join(tmp, name + "_affine.json"))),
                           ("bulge", bulge_stack(lo, hi, os.path.join(tmp, name + "_bulge.json")))):
            r = macro.warp_object(doc, obj, path, deflection=deflection, name="%s_%s" % (name, kind),
                                  report=lines.append)
            mesh = r["mesh"].Mesh
            V, F = macro.tessellate(obj, deflection)
            src = macro.to_mesh(V, F)
            result["cases"].append({
                "part": name, "stack": kind,
                "closed_form_volume": det_a * vol if kind == "affine" else None,
                "closed_form_centroid": (np.asarray(A) @ centroid + b).tolist() if kind == "affine" else None,
                # The tessellation's volume in double (FreeCAD's Mesh stores float32 points and sums in float).
                "det_a": det_a, "source_mesh_volume": ffd.mass_properties((V, F))["volume"], "source_area": src.Area,
                "source_volume_closed_form": vol, "deflection": deflection,
                "exact_volume": r["exact"]["volume"], "exact_centroid": r["exact"]["centroid"],
                "freecad_volume": r["freecad_volume"], "result_area": mesh.Area,
                "tolerance": r["warp"]["tolerance"], "triangles": r["triangles"],
                "is_solid": mesh.isSolid(), "non_manifolds": mesh.hasNonManifolds(),
                "self_intersections": mesh.hasSelfIntersections(),
                "part_solid": r["solid"] is not None,
                "part_solid_volume": r["solid"].Shape.Volume if r["solid"] is not None else None,
            })
    result["report_lines"] = lines
except Exception:
    result["error"] = traceback.format_exc()

with open(os.environ["FFD_FC_RESULT"], "w") as f:
    json.dump(result, f, indent=1)
