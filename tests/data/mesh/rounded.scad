// A rounded block by minkowski() of a cube and a sphere: a clean model whose 6-digit ASCII export
// can self-intersect; the binary STL (float32) of the same model is the clean reference.
$fn = 16;
minkowski() {
  cube([12, 8, 4], center = true);
  sphere(r = 1.5);
}
