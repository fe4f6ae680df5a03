// Level-set solid: construction and checks, trilinear sampling (value and gradient of the interpolant),
// classification directly and through a stack, surface samples, and mass properties by voxel quadrature.
//
// Mass (docs/design.md §5): ∫_{F(Ω)} g dy = ∫ H(-phi(x)) g(F(x)) det J(x) dx over the source, g in {1, y, y y^T}.
// Interior tiles (inactive, negative) are integrated exactly enough by tensor Gauss rules on sub-cubes; every
// voxel of a leaf node by the midpoint rule with a smoothed Heaviside
//   H_eps(s) = 1/2 (1 + s/eps + sin(pi s/eps)/pi)  for |s| < eps  (0 below, 1 above),
// whose symmetric smoothing error is O(eps^2 kappa) per unit area. The estimate is |V(eps) - V(2 eps)| / 2
// (the O(eps^2) term of V(eps) is a third of that difference) plus the grid's own representation error,
// (h^2 / 8) |kappa_1 + kappa_2| per unit area with the curvatures from the discrete Laplacian of phi.
#include "ffd/kernel/quadrature.hpp"
#include "ffd/solids/core/pullback.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/levelset/grid.hpp"

#include "sampling.hpp"

#include <openvdb/tools/Interpolation.h>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>

#include <Eigen/Geometry>

#include <cmath>
#include <mutex>

namespace ffd::solids {
namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;

constexpr double kPi = 3.14159265358979323846;

using detail::IndexMap;
using detail::trilinear;

PointClass classify_value(double d, double tol) {
  if (d > tol) return PointClass::Outside;
  if (d < -tol) return PointClass::Inside;
  return PointClass::Boundary;
}

double smoothed_heaviside(double s, double eps) {
  if (s <= -eps) return 0.0;
  if (s >= eps) return 1.0;
  const double t = s / eps;
  return 0.5 * (1.0 + t + std::sin(kPi * t) / kPi);
}

void accumulate(const kernel::DeformationStack& stack, const Vec3& x, double w, Moments& acc) {
  Vec3 y;
  Mat3 J;
  if (stack.empty()) {
    y = x;
    J.setIdentity();
  } else {
    stack.map_and_jacobian(x, y, J);
  }
  const double d = w * J.determinant();
  acc.m0 += d;
  acc.m1 += d * y;
  acc.m2.noalias() += (d * y) * y.transpose();
}

}  // namespace

void ensure_openvdb_initialized() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

std::unique_ptr<VdbSolid> make_vdb_solid(openvdb::FloatGrid::ConstPtr grid) {
  if (!grid) throw kernel::InvalidArgument("level set: null grid");
  const std::string name = grid->getName().empty() ? std::string("(unnamed)") : grid->getName();
  if (grid->getGridClass() != openvdb::GRID_LEVEL_SET)
    throw kernel::InvalidArgument("grid '" + name + "' is not a level set (its class is " +
                                  openvdb::GridBase::gridClassToString(grid->getGridClass()) +
                                  "); only narrow-band signed distance fields are solids");
  if (!grid->transform().isLinear() || !grid->transform().hasUniformScale())
    throw kernel::InvalidArgument("grid '" + name + "' has a non-uniform or non-linear transform (level sets need cubic voxels)");
  if (!(grid->background() > 0.0f))
    throw kernel::InvalidArgument("grid '" + name + "' has a non-positive background; a level set's is the band's half width");
  auto holder = std::make_shared<detail::VdbGridHolder>();
  holder->grid = std::move(grid);
  return detail::VdbSolidAccess::make(std::move(holder));
}

VdbSolid::VdbSolid(std::shared_ptr<const detail::VdbGridHolder> grid) : grid_(std::move(grid)) {
  if (!grid_ || !grid_->grid) throw kernel::InvalidArgument("VdbSolid: null grid");
  const FloatGrid& g = *grid_->grid;
  voxel_size_ = g.transform().voxelSize()[0];
  half_width_voxels_ = g.background() / voxel_size_;
  active_voxels_ = static_cast<std::size_t>(g.activeVoxelCount());
  name_ = g.getName();
  const openvdb::CoordBBox bb = g.evalActiveVoxelBoundingBox();
  if (!bb.empty()) {
    const IndexMap m(g.transform());
    for (int c = 0; c < 8; ++c) {
      const Vec3 p((c & 1) ? bb.max().x() + 0.5 : bb.min().x() - 0.5, (c & 2) ? bb.max().y() + 0.5 : bb.min().y() - 0.5,
                   (c & 4) ? bb.max().z() + 0.5 : bb.min().z() - 0.5);
      bounds_.extend(m.to_world(p));
    }
  }
}

VdbSolid::~VdbSolid() = default;

double VdbSolid::value(const Vec3& x) const {
  const FloatGrid& g = *grid_->grid;
  auto acc = g.getConstAccessor();
  return trilinear(acc, IndexMap(g.transform()).to_index(x), nullptr);
}

double VdbSolid::value_and_gradient(const Vec3& x, Vec3& gradient) const {
  const FloatGrid& g = *grid_->grid;
  auto acc = g.getConstAccessor();
  const IndexMap m(g.transform());
  Vec3 gi;
  const double v = trilinear(acc, m.to_index(x), &gi);
  gradient = m.A.transpose() * gi;
  return v;
}

void VdbSolid::classify(const double* xyz, std::size_t n, double tol, PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw kernel::InvalidArgument("classify: tolerance must be finite and >= 0");
  const FloatGrid& g = *grid_->grid;
  const IndexMap m(g.transform());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& r) {
    auto acc = g.getConstAccessor();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 x(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      out[i] = classify_value(trilinear(acc, m.to_index(x), nullptr), tol);
    }
  });
}

void VdbSolid::classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n, double tol,
                                 PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw kernel::InvalidArgument("classify: tolerance must be finite and >= 0");
  const FloatGrid& g = *grid_->grid;
  const IndexMap m(g.transform());
  const double band = g.background();
  classify_pulled_back(stack, xyz, n, 8192, out, [&] {
    return [&, acc = g.getConstAccessor()](const Vec3& x, kernel::InverseStatus) mutable {
      Vec3 gi;
      const double v = trilinear(acc, m.to_index(x), tol > 0.0 ? &gi : nullptr);
      // Beyond the narrow band (|v| = background) the distance is at least the band, so only band points
      // can fall in a band narrower than it; they get the first-order deformed distance.
      if (tol == 0.0 || std::abs(v) >= band) return classify_value(v, tol > 0.0 && std::abs(v) >= band ? 0.0 : tol);
      const Vec3 grad = m.A.transpose() * gi;
      const Mat3 J = stack.jacobian(x);
      const double gn = J.transpose().partialPivLu().solve(grad).norm();
      return classify_value(gn > 0.0 ? v / gn : v, tol);
    };
  });
}

std::vector<Vec3> VdbSolid::hull_samples() const {
  const FloatGrid& g = *grid_->grid;
  const IndexMap m(g.transform());
  const float h = static_cast<float>(voxel_size_);
  std::vector<Vec3> out;
  for (auto it = g.cbeginValueOn(); it; ++it) {
    if (std::abs(*it) <= h) {
      const Coord c = it.getCoord();
      out.push_back(m.to_world(Vec3(c.x(), c.y(), c.z())));
    }
  }
  return out;
}

HullCover VdbSolid::hull_cover() const {
  HullCover c;
  c.points = hull_samples();
  c.radius = 0.5 * std::sqrt(3.0) * voxel_size_;
  return c;
}

MassProperties VdbSolid::mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const {
  if (!std::isfinite(options.density)) throw kernel::InvalidArgument("mass properties: density must be finite");
  // The one contract of operations on deformed solids (ffd/solids/core/validity.hpp, docs/design.md §5).
  if (!options.assume_valid) require_certified(stack, *this);
  const FloatGrid& g = *grid_->grid;
  const FloatTree& tree = g.tree();
  const IndexMap m(g.transform());
  const double cell_volume = std::abs(m.W.determinant());
  const double h = voxel_size_;
  // Smoothing half widths in world units: 1.5 voxels, and twice that for the estimate (within the band).
  const double eps1 = std::min(1.5 * h, 0.5 * g.background());
  const double eps2 = 2.0 * eps1;

  // Gather interior tiles (negative inactive values at every level) and leaves.
  using RootT = FloatTree::RootNodeType;
  using Int2 = RootT::ChildNodeType;
  using Int1 = Int2::ChildNodeType;
  using LeafT = FloatTree::LeafNodeType;
  std::vector<openvdb::CoordBBox> tiles;
  std::vector<const LeafT*> leaves;
  const RootT& root = tree.root();
  for (auto it = root.cbeginValueAll(); it; ++it)
    if (*it < 0) tiles.push_back(openvdb::CoordBBox::createCube(it.getCoord(), Int2::DIM));
  for (auto c2 = root.cbeginChildOn(); c2; ++c2) {
    for (auto it = c2->cbeginValueAll(); it; ++it)
      if (*it < 0) tiles.push_back(openvdb::CoordBBox::createCube(it.getCoord(), Int1::DIM));
    for (auto c1 = c2->cbeginChildOn(); c1; ++c1) {
      for (auto it = c1->cbeginValueAll(); it; ++it)
        if (*it < 0) tiles.push_back(openvdb::CoordBBox::createCube(it.getCoord(), LeafT::DIM));
      for (auto l = c1->cbeginChildOn(); l; ++l) leaves.push_back(&*l);
    }
  }
  // Tiles -> sub-cubes of at most kCube voxels a side.
  constexpr int kCube = 32;
  struct Cube {
    Vec3 lo;  // index space, voxel-cell corner
    double size;
  };
  std::vector<Cube> cubes;
  for (const auto& t : tiles) {
    const int dim = t.dim().x();
    const int step = std::min(dim, dim >= 4096 ? 256 : kCube);
    for (int i = 0; i < dim; i += step)
      for (int j = 0; j < dim; j += step)
        for (int k = 0; k < dim; k += step)
          cubes.push_back({Vec3(t.min().x() + i - 0.5, t.min().y() + j - 0.5, t.min().z() + k - 0.5), double(step)});
  }
  const int ng = stack.empty() ? 2 : 4;  // Gauss 2 integrates 1, y, y y^T exactly on boxes; 4 for a smooth map
  const kernel::LineRule& gauss = kernel::gauss_legendre_01(ng);
  const double* gx = gauss.nodes.data();
  const double* gw = gauss.weights.data();

  struct Acc {
    Moments a, b;  // eps1, eps2 (tiles go into both)
    double representation = 0.0;
  };
  tbb::combinable<Acc> parts;
  const std::size_t total_items = cubes.size() + leaves.size();
  // Workers count their work; the hook runs on this thread only (kernel/progress.hpp).
  kernel::ProgressReporter progress(options.progress, total_items);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cubes.size(), 16), [&](const auto& r) {
    Acc& acc = parts.local();
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const Cube& q = cubes[c];
      Moments mo;
      for (int i = 0; i < ng; ++i)
        for (int j = 0; j < ng; ++j)
          for (int k = 0; k < ng; ++k) {
            const Vec3 p = q.lo + q.size * Vec3(gx[i], gx[j], gx[k]);
            accumulate(stack, m.to_world(p), cell_volume * q.size * q.size * q.size * gw[i] * gw[j] * gw[k], mo);
          }
      acc.a += mo;
      acc.b += mo;
    }
    progress.advance(r.size());
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 8), [&](const auto& r) {
    if (progress.cancelled()) return;
    Acc& acc = parts.local();
    auto va = g.getConstAccessor();
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      const LeafT& leaf = *leaves[l];
      for (auto it = leaf.cbeginValueAll(); it; ++it) {
        const double v = *it;
        const double s = -v;
        const double w1 = smoothed_heaviside(s, eps1), w2 = smoothed_heaviside(s, eps2);
        if (w1 == 0.0 && w2 == 0.0) continue;
        const Coord c = it.getCoord();
        const Vec3 x = m.to_world(Vec3(c.x(), c.y(), c.z()));
        if (w1 == w2) {
          Moments mo;
          accumulate(stack, x, cell_volume * w1, mo);
          acc.a += mo;
          acc.b += mo;
        } else {
          Moments mo;
          accumulate(stack, x, cell_volume, mo);
          Moments m1 = mo, m2 = mo;
          m1.m0 *= w1;
          m1.m1 *= w1;
          m1.m2 *= w1;
          m2.m0 *= w2;
          m2.m1 *= w2;
          m2.m2 *= w2;
          acc.a += m1;
          acc.b += m2;
        }
        // Representation error: ∫ delta_eps(phi) |lap phi| h^2/8 dx; for a distance field lap phi is the sum of
        // the principal curvatures and |grad phi| = 1, so this is ∫ (h^2/8)|kappa_1 + kappa_2| dA.
        if (std::abs(s) < eps1) {
          const double lap = (va.getValue(c.offsetBy(1, 0, 0)) + va.getValue(c.offsetBy(-1, 0, 0)) +
                              va.getValue(c.offsetBy(0, 1, 0)) + va.getValue(c.offsetBy(0, -1, 0)) +
                              va.getValue(c.offsetBy(0, 0, 1)) + va.getValue(c.offsetBy(0, 0, -1)) - 6.0 * v) /
                             (h * h);
          const double delta = 0.5 / eps1 * (1.0 + std::cos(kPi * s / eps1));
          acc.representation += cell_volume * delta * std::abs(lap) * h * h / 8.0;
        }
      }
    }
    progress.advance(r.size());
  });
  progress.throw_if_cancelled();
  Acc total;
  parts.combine_each([&](const Acc& p) {
    total.a += p.a;
    total.b += p.b;
    total.representation += p.representation;
  });
  MassProperties mp = mass_properties_from_moments(total.a, options.density);
  mp.method = "voxel_quadrature_smoothed_heaviside";
  // The representation term is measured on the source; det J scales it with the volume ratio of the deformed
  // and source solids (to first order).
  double ratio = 1.0;
  if (!stack.empty()) {
    const double v0 = mass_properties(kernel::DeformationStack(), MassOptions{}).volume;
    if (v0 != 0.0) ratio = std::abs(total.a.m0 / v0);
  }
  const double representation = total.representation * ratio;
  // Smoothing error ~ c eps^2: V(2 eps) - V(eps) ~ 3 c eps^2, so |ΔV| / 2 bounds V(eps)'s with a margin of 1.5.
  const double smoothing = 0.5 * std::abs(total.a.m0 - total.b.m0);
  mp.error_estimate = total.a.m0 != 0.0 ? (smoothing + representation) / std::abs(total.a.m0) : 0.0;
  return mp;
}

double estimate_band_voxels(double area, double voxel_size, double half_width_voxels) {
  return 2.0 * half_width_voxels * area / (voxel_size * voxel_size);
}

}  // namespace ffd::solids
