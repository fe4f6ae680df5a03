// Warping a level set through a deformation stack by inverse resampling (DESIGN.md §4).
//
// 1. Topology: every active source voxel is mapped forward (batched stack.map per leaf); its image is the box
//    y ± |J_leaf| (h/2, h/2, h/2) with J at the leaf centre (|J| entrywise, widened a little for J's variation
//    over the leaf); the target voxels whose centres lie in a box are marked, so the union has no holes however
//    much the map stretches. Where it compresses (sigma_min < 1) the image of the source band is thinner than
//    a full band, and so is the output's band there (no value beyond the source band is known; reported as
//    min_stretch). Nothing ever scans a dense box.
// 2. Values: for each marked voxel y, x = F^-1(y) (batched stack.inverse per leaf) and psi(y) = phi(x) from
//    the source's trilinear interpolant; voxels whose |psi| reaches the band are switched off. Then the
//    first-order distance psi / |grad psi|, with grad psi (= J^-T grad phi) by central differences of psi on the
//    target grid, and the signs of everything off the band are flood-filled.
// 3. Renormalisation with OpenVDB's own tools: LevelSetTracker (w first-order Eikonal iterations, then
//    trimming to the band; the default: it keeps the zero crossing where the resampling put it) or
//    levelSetRebuild (zero crossing -> mesh -> exact narrow band; a cleaner distance field, but the polygonised
//    surface is inscribed, which costs volume, and it is several times slower).
#include "ffd/solids/vdb_grid.hpp"

#include "vdb_sampling.hpp"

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

using LinearIndexMap = detail::IndexMap;

struct Stretch {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  double widen = 0.0;  // largest widening of the band-edge images, voxels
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
  // Source voxels within 1.5 voxels of the band's edge carry the band's boundary; their images are widened.
  const float edge_value = static_cast<float>((w - 1.5) * source.voxel_size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sleaves.leafCount(), 4), [&](const auto& r) {
    if (cancelled) return;
    MaskTree& mask = masks.local();
    openvdb::tree::ValueAccessor<MaskTree> macc(mask);
    Stretch& st = stretches.local();
    std::vector<double> pts(3 * 512);
    std::vector<unsigned char> edge(512);
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      const auto& leaf = sleaves.leaf(l);
      std::size_t n = 0;
      for (auto it = leaf.cbeginValueOn(); it; ++it) {
        const Coord c = it.getCoord();
        const Vec3 x = map.to_world(Vec3(c.x(), c.y(), c.z()));
        for (int a = 0; a < 3; ++a) pts[3 * n + a] = x[a];
        edge[n] = std::abs(*it) >= edge_value;
        ++n;
      }
      if (n == 0) continue;
      stack.map(pts.data(), pts.data(), n);
      const Coord o = leaf.origin();
      const Vec3 centre = map.to_world(Vec3(o.x() + 3.5, o.y() + 3.5, o.z() + 3.5));
      const Mat3 J = stack.jacobian(centre);
      const Eigen::JacobiSVD<Mat3> svd(J);
      const double smin = svd.singularValues().minCoeff();
      st.lo = std::min(st.lo, smin);
      st.hi = std::max(st.hi, svd.singularValues().maxCoeff());
      // Widening the band edges' images beyond the cells' images gains nothing where the map compresses: a
      // target voxel outside them maps outside the source band, where phi is the background, and is switched
      // off. The optional extra margin is for callers that distrust the leaf-centre Jacobian.
      const double widen = std::max(0, options.extra_dilation_voxels);
      st.widen = std::max(st.widen, widen);
      // Half extent of the image of a voxel's cell in target index units (J at the leaf centre, widened for
      // J's variation over the leaf). The union of these boxes covers the image of the band, so marking the
      // target voxels whose centres they contain leaves no holes, however much the map stretches.
      const Mat3 JA = (map.A * J * map.W).cwiseAbs();
      constexpr double kLeafVariation = 0.1;  // voxels; first-order change of the image over a leaf's half size
      const Vec3 e_inner = JA * Vec3::Constant(0.5) + Vec3::Constant(kLeafVariation);
      const Vec3 e_edge = e_inner + Vec3::Constant(widen);
      for (std::size_t q = 0; q < n; ++q) {
        const Vec3 p = map.to_index(Vec3(pts[3 * q], pts[3 * q + 1], pts[3 * q + 2]));
        const Vec3& e = edge[q] ? e_edge : e_inner;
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
    stretch.widen = std::max(stretch.widen, s.widen);
  });
  if (!std::isfinite(stretch.lo)) stretch.lo = stretch.hi = 1.0;
  result.min_stretch = stretch.lo;
  result.max_stretch = stretch.hi;
  result.dilation_voxels = static_cast<int>(std::ceil(stretch.widen));
  result.candidate_voxels = static_cast<std::size_t>(mask.activeVoxelCount());
  if (result.candidate_voxels > options.max_voxels)
    throw ResourceLimit("level-set warp would evaluate " + std::to_string(result.candidate_voxels) +
                                  " voxels (limit " + std::to_string(options.max_voxels) + ")");

  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  result.seconds_topology = elapsed();

  // ---- 2. values: psi = phi(F^-1(y)) on the mask, then the first-order distance psi / |grad psi|.
  FloatGrid::Ptr target =
      FloatGrid::create(std::make_shared<FloatTree>(mask, background, openvdb::TopologyCopy()));
  target->setTransform(src.transform().copy());
  target->setGridClass(openvdb::GRID_LEVEL_SET);
  target->setName(src.getName());
  openvdb::tree::LeafManager<FloatTree> tleaves(target->tree());
  std::atomic<std::size_t> failures{0};
  kernel::InverseOptions inverse_options;
  {
    double diameter = 0.0;
    for (std::size_t i = 0; i < stack.size(); ++i) diameter = std::max(diameter, stack.stage(i).diameter());
    if (diameter > 0.0) inverse_options.tolerance_rel = std::max(1e-15, options.inverse_tolerance_voxels * source.voxel_size() / diameter);
  }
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
      stack.inverse(pts.data(), pre.data(), status.data(), n, inverse_options);
      for (std::size_t q = 0; q < n; ++q) {
        float value = background;
        if (status[q] == kernel::InverseStatus::Converged || status[q] == kernel::InverseStatus::Identity) {
          const Vec3 x(pre[3 * q], pre[3 * q + 1], pre[3 * q + 2]);
          const double phi = detail::trilinear(sacc, map.to_index(x), nullptr);
          value = static_cast<float>(std::clamp(phi, -double(background), double(background)));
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
  {
    // grad psi = J^-T grad phi; it is taken by central differences of psi on the target grid itself (O(h^2),
    // and no Jacobian per voxel). Only voxels whose six neighbours are inside the band are rescaled; results go
    // to an auxiliary buffer (initialised as a copy by the LeafManager) so every difference reads the unscaled
    // values. Neighbours inside the leaf are read from its buffer directly, the others through an accessor.
    openvdb::tree::LeafManager<FloatTree> lm(target->tree(), 1);
    const FloatTree& tt = target->tree();
    const Mat3 At = map.A.transpose() * 0.5;  // central difference: (psi(+1) - psi(-1)) / 2 per index unit
    using Leaf = FloatTree::LeafNodeType;
    constexpr int kDim = static_cast<int>(Leaf::DIM);
    constexpr int kStride[3] = {kDim * kDim, kDim, 1};  // LeafNode offset = (x * DIM + y) * DIM + z
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lm.leafCount(), 4), [&](const auto& r) {
      openvdb::tree::ValueAccessor<const FloatTree> acc(tt);
      for (std::size_t l = r.begin(); l != r.end(); ++l) {
        const Leaf& leaf = lm.leaf(l);
        const float* data = leaf.buffer().data();
        float* out = lm.getBuffer(l, 1).data();
        for (auto it = leaf.getValueMask().beginOn(); it; ++it) {
          const openvdb::Index pos = it.pos();
          const int ijk[3] = {int(pos >> (2 * Leaf::LOG2DIM)), int((pos >> Leaf::LOG2DIM) & (kDim - 1)),
                              int(pos & (kDim - 1))};
          float n[6];
          bool inside_band = true;
          for (int a = 0; a < 3 && inside_band; ++a) {
            for (int side = 0; side < 2; ++side) {
              const int step = side == 0 ? -1 : 1;
              const int q = ijk[a] + step;
              if (q >= 0 && q < kDim) {
                n[2 * a + side] = data[pos + step * kStride[a]];
              } else {
                Coord c = leaf.offsetToGlobalCoord(pos);
                c[a] += step;
                n[2 * a + side] = acc.getValue(c);
              }
            }
            inside_band = std::abs(n[2 * a]) < background && std::abs(n[2 * a + 1]) < background;
          }
          if (!inside_band) continue;
          const double gn = (At * Vec3(n[1] - n[0], n[3] - n[2], n[5] - n[4])).norm();
          constexpr double kFlat = 1e-3;  // |grad| of a distance field is ~1; below this the rescale is noise
          if (gn > kFlat)
            out[pos] = static_cast<float>(std::clamp(data[pos] / gn, -double(background), double(background)));
        }
      }
    });
    lm.swapLeafBuffer(1);
  }
  openvdb::tools::pruneLevelSet(target->tree());
  openvdb::tools::signedFloodFill(target->tree());

  result.seconds_values = elapsed() - result.seconds_topology;

  // ---- 3. renormalise.
  FloatGrid::Ptr out;
  if (options.renormalization == Renormalization::Rebuild) {
    const float wf = static_cast<float>(w);
    out = openvdb::tools::levelSetRebuild(*target, 0.0f, wf, wf, &target->transform());
  } else {
    openvdb::tools::LevelSetTracker<FloatGrid> tracker(*target);
    tracker.setSpatialScheme(openvdb::math::FIRST_BIAS);
    tracker.setTemporalScheme(openvdb::math::TVD_RK1);
    tracker.setNormCount(options.normalize_iterations >= 0 ? options.normalize_iterations
                                                         : static_cast<int>(std::ceil(w)));
    tracker.normalize();
    tracker.prune();
    out = target;
  }
  out->setGridClass(openvdb::GRID_LEVEL_SET);
  out->setName(src.getName());
  if (!report(options.progress, 1.0)) throw Cancelled();
  result.solid = make_vdb_solid(out);
  result.target_active_voxels = result.solid->active_voxels();
  result.seconds = elapsed();
  result.seconds_renormalize = result.seconds - result.seconds_topology - result.seconds_values;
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
