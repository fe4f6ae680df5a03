// A CSG bracket (OpenSCAD 2021.01): a plate with a rib, a through hole and a counterbore.
// CSG output has slivers (OpenSCAD 2021.01 exports it as triangles, in OFF too; quads come from
// polyhedron_mixed.off).
$fn = 24;
difference() {
  union() {
    cube([40, 20, 4]);
    translate([0, 8, 0]) cube([40, 4, 16]);
  }
  translate([10, 10, -1]) cylinder(r = 3, h = 6);
  translate([30, 10, 2]) cylinder(r = 5, h = 3);
  translate([20, -1, 12]) rotate([-90, 0, 0]) cylinder(r = 2.5, h = 22);
}
