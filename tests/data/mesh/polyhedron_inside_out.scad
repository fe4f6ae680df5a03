// A box written with polyhedron() and every face wound clockwise seen from outside (inside-out):
// OpenSCAD 2021.01 passes the winding straight through to the export.
polyhedron(
  points = [[0,0,0], [10,0,0], [10,6,0], [0,6,0], [0,0,4], [10,0,4], [10,6,4], [0,6,4]],
  faces = [[0,1,2,3], [4,7,6,5], [0,4,5,1], [1,5,6,2], [2,6,7,3], [3,7,4,0]]);
