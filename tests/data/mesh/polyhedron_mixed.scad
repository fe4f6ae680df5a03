// A triangular prism written with polyhedron() and mixed winding: two faces outward, the rest inward.
// OFF export keeps the quads.
polyhedron(
  points = [[0,0,0], [8,0,0], [0,5,0], [0,0,7], [8,0,7], [0,5,7]],
  faces = [[0,2,1], [3,4,5], [0,1,4,3], [1,2,5,4], [0,3,5,2]]);
