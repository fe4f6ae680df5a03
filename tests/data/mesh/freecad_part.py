# FreeCAD 0.20 (freecadcmd): a filleted block with a through hole, tessellated with MeshPart.meshFromShape
# and written as binary STL, ASCII STL, OBJ (with normals: "f 1//1"), binary PLY and OFF.
# Usage: freecadcmd freecad_part.py   (writes into the directory in FFD_OUT, default: this script's folder)
import os
import FreeCAD
import Part
import Mesh
import MeshPart

out = os.environ.get("FFD_OUT", os.path.dirname(os.path.abspath(__file__)))

def make_shape():
    # Rebuilt for each use: FreeCAD caches triangulations on shapes.
    box = Part.makeBox(30, 20, 10)
    box = box.makeFillet(2.0, box.Edges[:4])
    hole = Part.makeCylinder(4, 10, FreeCAD.Vector(15, 10, 0))
    return box.cut(hole)

mesh = MeshPart.meshFromShape(Shape=make_shape(), LinearDeflection=0.1, AngularDeflection=0.3, Relative=False)
for name in ["freecad_part_bin.stl", "freecad_part.obj", "freecad_part.ply", "freecad_part.off"]:
    mesh.write(os.path.join(out, name))
# ".ast" is FreeCAD's ASCII STL; rename to .stl.
mesh.write(os.path.join(out, "freecad_part_ascii.ast"))
os.replace(os.path.join(out, "freecad_part_ascii.ast"), os.path.join(out, "freecad_part_ascii.stl"))
with open(os.path.join(out, "freecad_part.txt"), "w") as f:
    f.write("facets %d volume %.17g solid %d\n" % (mesh.CountFacets, mesh.Volume, int(mesh.isSolid())))
