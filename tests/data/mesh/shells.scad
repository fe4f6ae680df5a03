// Two shells plus a cavity: a hollow cube (outer and inner boundary) and a separate small block.
difference() {
  cube(20, center = true);
  cube(10, center = true);
}
translate([30, 0, 0]) cube([5, 6, 7]);
