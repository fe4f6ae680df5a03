// A triangular prism written with polyhedron() and mixed winding: the bottom and the x = 0 face are clockwise
// seen from outside (OpenSCAD's convention), the other three counter-clockwise.
polyhedron(
  points = [[0,0,0], [8,0,0], [0,5,0], [0,0,7], [8,0,7], [0,5,7]],
  faces = [[0,1,2], [3,4,5], [0,1,4,3], [1,2,5,4], [0,2,5,3]]);
