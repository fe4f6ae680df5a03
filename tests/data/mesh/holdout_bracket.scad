// An L-bracket as a CAD user would model it (OpenSCAD 2021.01): a 60 x 40 x 5 plate, a 5 x 40 x 45 upright,
// a gusset between them, two 6.5 mm holes in the plate (one counterbored) and an 8 mm hole in the upright.
$fn = 40;
difference() {
  union() {
    cube([60, 40, 5]);
    cube([5, 40, 45]);
    // Gusset: a right triangle in the xz plane, 4 mm thick, centred on y = 20.
    translate([0, 22, 0]) rotate([90, 0, 0]) linear_extrude(4) polygon([[5, 5], [30, 5], [5, 30]]);
  }
  translate([48, 10, -1]) cylinder(d = 6.5, h = 7);
  translate([48, 30, -1]) cylinder(d = 6.5, h = 7);
  translate([48, 30, 2.5]) cylinder(d = 11, h = 3);  // counterbore, 2.5 deep
  translate([-1, 20, 35]) rotate([0, 90, 0]) cylinder(d = 8, h = 7);
}
