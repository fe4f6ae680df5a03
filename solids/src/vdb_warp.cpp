// Warping a level set through a deformation stack by inverse resampling (DESIGN.md §4).
//
// 1. Topology: every active source voxel is mapped forward (batched stack.map per leaf); its image is the box
//    y ± |J_leaf| (h/2, h/2, h/2) with J at the leaf centre (|J| entrywise), plus one voxel for J's variation
//    over the leaf; all target voxels meeting that box are marked. The union is dilated by
//    ceil(w (1 - sigma_min)) + extra voxels: where the map compresses (sigma_min < 1) the image of the source's
//    band is thinner than a full band. Nothing ever scans a dense box.
// 2. Values: for each marked voxel y, x = F^-1(y) (batched stack.inverse per leaf), phi and grad phi of the
//    source's trilinear interpolant at x, and the first-order distance phi / |J(x)^-T grad phi|
//    (grad of phi∘F^-1 is J^-T grad phi). Voxels whose |value| reaches the band are switched off, then the
//    signs of everything off the band are flood-filled.
// 3. Renormalisation with OpenVDB's own tools: LevelSetTracker (2w first-order Eikonal iterations, then
//    trimming to the band; the default: it keeps the zero crossing where the resampling put it) or
//    levelSetRebuild (zero crossing -> mesh -> exact narrow band; a cleaner distance field, but the polygonised
//    surface is inscribed, which costs volume, and it is several times slower).
#include "ffd/solids/vdb_grid.hpp"

#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/LevelSetTracker.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <atomic>
#include <chrono>
#include <cmath>

namespace ffd::solids {
namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;
using openvdb::MaskTree;

struct LinearIndexMap {
  Mat3 A, W;
  Vec3 o, w0;
  explicit LinearIndexMap(const openvdb::math::Transform& xf) {
    const openvdb::Vec3d p0 = xf.worldToIndex(openvdb::Vec3d(0, 0, 0));
    o = Vec3(p0.x(), p0.y(), p0.z());
    for (int c = 0; c < 3; ++c) {
      openvdb::Vec3d e(0, 0, 0);
      e[c] = 1.0;
      const openvdb::Vec3d p = xf.worldToIndex(e);
      A.col(c) = Vec3(p.x(), p.y(), p.z()) - o;
    }
    W = A.inverse();
    w0 = -W * o;
  }
  Vec3 to_index(const Vec3& x) const { return o + A * x; }
  Vec3 to_world(const Vec3& p) const { return w0 + W * p; }
};

template <class Accessor>
double trilinear(Accessor& acc, const Vec3& p, Vec3& g) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const Coord c(static_cast<int>(fx), static_cast<int>(fy), static_cast<int>(fz));
  const double u = p.x() - fx, v = p.y() - fy, w = p.z() - fz;
  double d[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) d[i][j][k] = acc.getValue(c.offsetBy(i, j, k));
  const double c00 = d[0][0][0] + (d[0][0][1] - d[0][0][0]) * w, c01 = d[0][1][0] + (d[0][1][1] - d[0][1][0]) * w;
  const double c10 = d[1][0][0] + (d[1][0][1] - d[1][0][0]) * w, c11 = d[1][1][0] + (d[1][1][1] - d[1][1][0]) * w;
  const double c0 = c00 + (c01 - c00) * v, c1 = c10 + (c11 - c10) * v;
  g[0] = c1 - c0;
  g[1] = (1 - u) * (c01 - c00) + u * (c11 - c10);
  const double e00 = d[0][0][1] - d[0][0][0], e01 = d[0][1][1] - d[0][1][0];
  const double e10 = d[1][0][1] - d[1][0][0], e11 = d[1][1][1] - d[1][1][0];
  g[2] = (1 - u) * ((1 - v) * e00 + v * e01) + u * ((1 - v) * e10 + v * e11);
  return c0 + (c1 - c0) * u;
}

struct Stretch {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
};

bool report(const ProgressFn& progress, double f) { return !progress || progress(f); }

}  // namespace

namespace {
VdbWarpResult warp_impl(const VdbSolid& source, const kernel::DeformationStack& stack, const VdbWarpOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const FloatGrid& src = vdb_grid(source);
  const FloatTree& stree = src.tree();
  const LinearIndexMap map(src.transform());
  const float background = src.background();
  const double w = source.half_width_voxels();
  VdbWarpResult result;
  result.source_active_voxels = source.active_voxels();

  // ---- 1. forward image of the active voxels -> target mask.
  openvdb::tree::LeafManager<const FloatTree> sleaves(stree);
  tbb::combinable<MaskTree> masks;
  tbb::combinable<Stretch> stretches;
  std::atomic<bool> cancelled{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sleaves.leafCount(), 4), [&](const auto& r) {
    if (cancelled) return;
    MaskTree& mask = masks.local();
    openvdb::tree::ValueAccessor<MaskTree> macc(mask);
    Stretch& st = stretches.local();
    std::vector<double> pts(3 * 512);
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      const auto& leaf = sleaves.leaf(l);
      std::size_t n = 0;
      for (auto it = leaf.cbeginValueOn(); it; ++it) {
        const Coord c = it.getCoord();
        const Vec3 x = map.to_world(Vec3(c.x(), c.y(), c.z()));
        for (int a = 0; a < 3; ++a) pts[3 * n + a] = x[a];
        ++n;
      }
      if (n == 0) continue;
      stack.map(pts.data(), pts.data(), n);
      const Coord o = leaf.origin();
      const Vec3 centre = map.to_world(Vec3(o.x() + 3.5, o.y() + 3.5, o.z() + 3.5));
      const Mat3 J = stack.jacobian(centre);
      const Eigen::JacobiSVD<Mat3> svd(J);
      st.lo = std::min(st.lo, svd.singularValues().minCoeff());
      st.hi = std::max(st.hi, svd.singularValues().maxCoeff());
      // Half extent of the image of a voxel's cell in target index units (J at the leaf centre, widened for
      // J's variation over the leaf). The union of these boxes covers the image of the band, so marking the
      // target voxels whose centres they contain leaves no holes, however much the map stretches.
      const Mat3 JA = (map.A * J * map.W).cwiseAbs();
      constexpr double kLeafVariation = 0.1;  // voxels; first-order change of the image over a leaf's half size
      const Vec3 e = JA * Vec3::Constant(0.5) + Vec3::Constant(kLeafVariation);
      for (std::size_t q = 0; q < n; ++q) {
        const Vec3 p = map.to_index(Vec3(pts[3 * q], pts[3 * q + 1], pts[3 * q + 2]));
        const Vec3 lo = p - e, hi = p + e;
        const Coord clo(static_cast<int>(std::ceil(lo.x())), static_cast<int>(std::ceil(lo.y())),
                        static_cast<int>(std::ceil(lo.z())));
        const Coord chi(static_cast<int>(std::floor(hi.x())), static_cast<int>(std::floor(hi.y())),
                        static_cast<int>(std::floor(hi.z())));
        for (int i = clo.x(); i <= chi.x(); ++i)
          for (int j = clo.y(); j <= chi.y(); ++j)
            for (int k = clo.z(); k <= chi.z(); ++k) macc.setValueOn(Coord(i, j, k));
      }
    }
    if (!report(options.progress, 0.1 * double(r.end()) / double(std::max<std::size_t>(1, sleaves.leafCount()))))
      cancelled = true;
  });
  if (cancelled) throw Cancelled();
  MaskTree mask;
  masks.combine_each([&](const MaskTree& m) { mask.topologyUnion(m); });
  Stretch stretch;
  stretches.combine_each([&](const Stretch& s) {
    stretch.lo = std::min(stretch.lo, s.lo);
    stretch.hi = std::max(stretch.hi, s.hi);
  });
  if (!std::isfinite(stretch.lo)) stretch.lo = stretch.hi = 1.0;
  result.min_stretch = stretch.lo;
  result.max_stretch = stretch.hi;
  result.dilation_voxels =
      static_cast<int>(std::ceil(w * std::max(0.0, 1.0 - stretch.lo))) + std::max(0, options.extra_dilation_voxels);
  if (result.dilation_voxels > 0)
    openvdb::tools::dilateActiveValues(mask, result.dilation_voxels, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::IGNORE_TILES);
  result.candidate_voxels = static_cast<std::size_t>(mask.activeVoxelCount());
  if (result.candidate_voxels > options.max_voxels)
    throw ResourceLimit("level-set warp would evaluate " + std::to_string(result.candidate_voxels) +
                                  " voxels (limit " + std::to_string(options.max_voxels) + ")");

  // ---- 2. values phi(F^-1(y)) / |J^-T grad phi| on the mask.
  FloatGrid::Ptr target =
      FloatGrid::create(std::make_shared<FloatTree>(mask, background, openvdb::TopologyCopy()));
  target->setTransform(src.transform().copy());
  target->setGridClass(openvdb::GRID_LEVEL_SET);
  target->setName(src.getName());
  openvdb::tree::LeafManager<FloatTree> tleaves(target->tree());
  std::atomic<std::size_t> failures{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tleaves.leafCount(), 2), [&](const auto& r) {
    if (cancelled) return;
    auto sacc = src.getConstAccessor();
    std::vector<double> pts(3 * 512), pre(3 * 512);
    std::vector<kernel::InverseStatus> status(512);
    std::vector<openvdb::Index> offsets(512);
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      auto& leaf = tleaves.leaf(l);
      std::size_t n = 0;
      for (auto it = leaf.cbeginValueOn(); it; ++it) {
        const Coord c = it.getCoord();
        const Vec3 y = map.to_world(Vec3(c.x(), c.y(), c.z()));
        for (int a = 0; a < 3; ++a) pts[3 * n + a] = y[a];
        offsets[n++] = it.pos();
      }
      stack.inverse(pts.data(), pre.data(), status.data(), n);
      for (std::size_t q = 0; q < n; ++q) {
        float value = background;
        if (status[q] == kernel::InverseStatus::Converged || status[q] == kernel::InverseStatus::Identity) {
          const Vec3 x(pre[3 * q], pre[3 * q + 1], pre[3 * q + 2]);
          Vec3 gi;
          const double phi = trilinear(sacc, map.to_index(x), gi);
          double d = phi;
          if (std::abs(phi) < background) {
            const Vec3 grad = map.A.transpose() * gi;
            const Mat3 J = stack.empty() ? Mat3::Identity() : stack.jacobian(x);
            const double gn = J.transpose().partialPivLu().solve(grad).norm();
            constexpr double kFlat = 1e-3;  // |grad| of a distance field is ~1; below this the rescale is noise
            if (gn > kFlat) d = phi / gn;
          }
          value = static_cast<float>(std::clamp(d, -double(background), double(background)));
        } else if (status[q] == kernel::InverseStatus::Failed) {
          ++failures;
        }
        if (std::abs(value) >= background) {
          leaf.setValueOff(offsets[q], value);
        } else {
          leaf.setValueOnly(offsets[q], value);
        }
      }
    }
    if (!report(options.progress, 0.1 + 0.6 * double(r.end()) / double(std::max<std::size_t>(1, tleaves.leafCount()))))
      cancelled = true;
  });
  if (cancelled) throw Cancelled();
  result.inverse_failures = failures;
  openvdb::tools::pruneLevelSet(target->tree());
  openvdb::tools::signedFloodFill(target->tree());

  // ---- 3. renormalise.
  FloatGrid::Ptr out;
  if (options.renormalization == Renormalization::Rebuild) {
    const float wf = static_cast<float>(w);
    out = openvdb::tools::levelSetRebuild(*target, 0.0f, wf, wf, &target->transform());
  } else {
    openvdb::tools::LevelSetTracker<FloatGrid> tracker(*target);
    tracker.setSpatialScheme(openvdb::math::FIRST_BIAS);
    tracker.setTemporalScheme(openvdb::math::TVD_RK1);
    tracker.setNormCount(static_cast<int>(std::ceil(2.0 * w)));
    tracker.normalize();
    tracker.prune();
    out = target;
  }
  out->setGridClass(openvdb::GRID_LEVEL_SET);
  out->setName(src.getName());
  if (!report(options.progress, 1.0)) throw Cancelled();
  result.solid = make_vdb_solid(out);
  result.target_active_voxels = result.solid->active_voxels();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}
}  // namespace

VdbWarpResult warp_level_set(const VdbSolid& source, const kernel::DeformationStack& stack,
                             const VdbWarpOptions& options) {
  try {
    return warp_impl(source, stack, options);
  } catch (const openvdb::Exception& e) {
    throw kernel::InvalidArgument(std::string("level-set warp: OpenVDB refused: ") + e.what());
  }
}

}  // namespace ffd::solids
