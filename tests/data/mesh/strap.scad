// A flat strap, 80 x 12 x 4 mm, with three 5 mm holes and a slot, placed inside the box
// [0,82] x [0,14] x [0,6] so that a global lattice on that box can bend it (tests/cli: the 180-degree bend
// of the certificate family, warped and checked closed, manifold and free of self-intersections).
$fn = 32;
translate([1, 1, 1]) difference() {
  cube([80, 12, 4]);
  for (x = [10, 40, 70]) translate([x, 6, -1]) cylinder(d = 5, h = 6);
  translate([21, 4, -1]) cube([10, 4, 6]);
}
