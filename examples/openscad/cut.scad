// The twisted bar back in OpenSCAD: ffd's warped mesh imported into a difference() that cuts a slot through the
// untwisted end and chamfers the turned one.
//   openscad -o result.stl --export-format binstl cut.scad
// `warped` is the file `ffd warp` wrote (relative to this file); run.sh passes it with -D.
warped = "warped.stl";
difference() {
  import(warped);
  translate([1, 4.5, -1]) cube([2, 3, 10]);   // clear of the counterbore (x >= 3.5)
  translate([60, 6, 4]) rotate([0, 0, 45]) cube([6, 6, 20], center = true);
}
