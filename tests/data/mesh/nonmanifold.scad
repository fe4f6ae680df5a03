// Two cubes that share only an edge: the union is non-manifold along that edge.
cube(10);
translate([10, 10, 0]) cube(10);
