// A box written with polyhedron() with every face counter-clockwise seen from outside. OpenSCAD expects
// clockwise, so this solid is inside-out, and OpenSCAD 2021.01 passes the winding straight to the export.
polyhedron(
  points = [[0,0,0], [10,0,0], [10,6,0], [0,6,0], [0,0,4], [10,0,4], [10,6,4], [0,6,4]],
  faces = [[0,3,2,1], [4,5,6,7], [0,1,5,4], [1,2,6,5], [2,3,7,6], [3,0,4,7]]);
