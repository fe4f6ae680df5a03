// A bar with a through hole and a counterbore (OpenSCAD 2021.01), to be twisted by ffd and cut again by cut.scad.
//   openscad -o part.stl --export-format binstl part.scad
// Binary STL keeps float32 coordinates; ASCII STL carries 6 significant digits, which can make a clean CSG model
// self-intersect (docs/design.md §6).
$fn = 32;
difference() {
  cube([60, 12, 8]);
  translate([8, 6, -1]) cylinder(r = 3, h = 10);
  translate([8, 6, 5]) cylinder(r = 4.5, h = 4);
}
