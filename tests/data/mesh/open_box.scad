// A box with its top face missing (polyhedron()): OpenSCAD exports it with a warning; not a closed solid.
polyhedron(
  points = [[0,0,0], [10,0,0], [10,6,0], [0,6,0], [0,0,4], [10,0,4], [10,6,4], [0,6,4]],
  faces = [[0,3,2,1], [0,1,5,4], [1,2,6,5], [2,3,7,6], [3,0,4,7]]);
