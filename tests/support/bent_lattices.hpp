// The certificate family of global lattices CAD users make (docs/certificates.md): a bar bent along a
// circular sector, a bar twisted about its axis, and an S-bend. Control points sit on the swept shape (the
// Bernstein map is then close to, not exactly, the sweep); each map is injective by construction for the
// parameters the tests call valid (a bend below a full turn with its centre of curvature outside the bar, any
// twist, an S-bend whose curvature radius exceeds half the width), and a bend past a full turn overlaps
// itself. Shared by the tests and bench_kernel.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

namespace ffd::test {

struct BarShape {
  double length = 10.0;  // along the bent or twisted axis, world units
  double width = 1.0;    // toward the centre of curvature (bend) / cross-section side (twist)
  double height = 1.0;
};

/// A bar [0,length] x [0,width] x [0,height] and a global lattice of degree (l,1,1) whose control points sit
/// on a circular sector of `degrees` (centreline radius R = length / angle, bending toward +y, the centreline
/// keeping its length). 0 degrees is the identity.
kernel::BernsteinLattice bent_bar(double degrees, int l = 6, const BarShape& bar = {});

/// A bar [-w/2,w/2] x [-h/2,h/2] x [0,length] and a global lattice of degree (1,1,n) whose k-th cross-section
/// of control points is turned by degrees * k / n about the z axis (the bar's axis).
kernel::BernsteinLattice twisted_bar(double degrees, int n = 8, const BarShape& bar = {});

/// A bar bent one way and back (the heading of the centreline is degrees * (1 - cos 2 pi sigma) / 2, so the
/// curvature changes sign halfway): an S-bend of a bar [0,length] x [0,width] x [0,height], degree (l,1,1).
kernel::BernsteinLattice s_bent_bar(double degrees, int l = 8, const BarShape& bar = {});

}  // namespace ffd::test
