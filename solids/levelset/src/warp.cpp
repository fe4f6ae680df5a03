// Warping a level set through a deformation stack by inverse resampling (docs/design.md §4).
//
// 1. Topology: every active source voxel is mapped forward (batched stack.map per leaf); its image is the box
//    y ± |J_leaf| (h/2, h/2, h/2) with J at the leaf centre (|J| entrywise, widened a little for J's variation
//    over the leaf); the target voxels whose centres lie in a box are marked, so the union has no holes however
//    much the map stretches. Where it compresses (sigma_min < 1) the image of the source band is thinner than
//    a full band (no value beyond the source band is known; min_stretch); step 3 grows it back. Nothing ever
//    scans a dense box.
// 2. Values: for each marked voxel y, x = F^-1(y) (batched stack.inverse per leaf) and psi(y) = phi(x) from
//    the source's trilinear interpolant; voxels whose |psi| reaches the band are switched off. Then the
//    first-order distance psi / |grad psi|, with grad psi (= J^-T grad phi) by central differences of psi on the
//    target grid, and the signs of everything off the band are flood-filled.
// 3. Renormalisation: LevelSetTracker's scheme (w - 1 first-order Eikonal iterations, then trimming to the band,
//    run on leaf buffers by normalize_level_set; the default: it keeps the zero crossing where the resampling put
//    it; where the map compressed the band, it is then grown back to the full width by first-order Eikonal
//    layers) or levelSetRebuild (zero crossing -> mesh -> exact narrow band; a cleaner distance field, but the
//    polygonised surface is inscribed, which costs volume, and it is several times slower).
#include "ffd/solids/levelset/grid.hpp"

#include "sampling.hpp"
#include "warp_unchecked.hpp"

#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <utility>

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


/// First-order Eikonal update of a voxel from the smallest |value| of its active neighbours along each axis
/// (m, any order; infinity where an axis has none), as in fast marching: the d >= every m used solving
/// sum_a (d - m_a)^2 = h^2.
double eikonal_update(std::array<double, 3> m, double h) {
  std::sort(m.begin(), m.end());
  double d = m[0] + h;
  if (d > m[1]) {
    d = 0.5 * (m[0] + m[1] + std::sqrt(std::max(0.0, 2 * h * h - (m[0] - m[1]) * (m[0] - m[1]))));
    if (d > m[2]) {
      const double s = m[0] + m[1] + m[2];
      const double q = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
      d = (s + std::sqrt(std::max(0.0, s * s - 3 * (q - h * h)))) / 3;
    }
  }
  return d;
}

/// Where the map compresses (singular value sigma < 1), the image of the source's band is only about
/// sigma * w voxels wide, and no value beyond the source band is known there. This grows such a band back to
/// the grid's half width (its background): from the band-edge voxels (`edges`: voxels that had a face neighbour
/// off the band when the values were made) still active and more than half a voxel inside the band's width, the
/// inactive neighbours are activated layer by layer with first-order Eikonal distances (their signs are the
/// flood-filled inactive values'), until a layer would reach the background: where the band has its full width,
/// the candidates' distances reach it at once. Returns the voxels added.
std::size_t restore_band_width(FloatGrid& grid, tbb::combinable<std::vector<Coord>>& edges) {
  FloatTree& tree = grid.tree();
  const double bg = grid.background();
  const double h = grid.voxelSize()[0];
  const double frontier_limit = bg - 0.5 * h;
  static const Coord kFace[6] = {Coord(-1, 0, 0), Coord(1, 0, 0), Coord(0, -1, 0),
                                 Coord(0, 1, 0),  Coord(0, 0, -1), Coord(0, 0, 1)};
  std::vector<Coord> frontier;
  {
    openvdb::tree::ValueAccessor<const FloatTree> acc(tree);
    edges.combine_each([&](std::vector<Coord>& part) {
      for (const Coord& c : part) {
        float v;
        if (acc.probeValue(c, v) && std::abs(v) < frontier_limit) frontier.push_back(c);
      }
      std::vector<Coord>().swap(part);  // freed as it is read
    });
  }
  std::size_t added = 0;
  const int max_layers = static_cast<int>(std::ceil(bg / h)) + 1;
  for (int layer = 0; layer < max_layers && !frontier.empty(); ++layer) {
    // The inactive face neighbours of the frontier, each once per thread (a thread-local mask; a voxel two
    // threads both found is skipped when the layer is inserted).
    std::vector<Coord> candidates;
    {
      tbb::combinable<std::pair<MaskTree, std::vector<Coord>>> found;
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, frontier.size(), 512), [&](const auto& r) {
        openvdb::tree::ValueAccessor<const FloatTree> acc(tree);
        auto& [seen, out] = found.local();
        openvdb::tree::ValueAccessor<MaskTree> sacc(seen);
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          for (const Coord& f : kFace) {
            const Coord c = frontier[i] + f;
            if (acc.isValueOn(c) || sacc.isValueOn(c)) continue;
            sacc.setValueOn(c);
            out.push_back(c);
          }
      });
      found.combine_each([&](const auto& part) { candidates.insert(candidates.end(), part.second.begin(), part.second.end()); });
    }
    std::vector<float> values(candidates.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 256), [&](const auto& r) {
      openvdb::tree::ValueAccessor<const FloatTree> acc(tree);
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const Coord c = candidates[i];
        std::array<double, 3> m;
        m.fill(std::numeric_limits<double>::infinity());
        for (int f = 0; f < 6; ++f) {
          float v;
          if (acc.probeValue(c + kFace[f], v)) m[f / 2] = std::min(m[f / 2], double(std::abs(v)));
        }
        const double d = eikonal_update(m, h);
        values[i] = d < bg ? static_cast<float>(acc.getValue(c) < 0 ? -d : d) : std::numeric_limits<float>::quiet_NaN();
      }
    });
    frontier.clear();
    openvdb::tree::ValueAccessor<FloatTree> acc(tree);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (std::isnan(values[i]) || acc.isValueOn(candidates[i])) continue;
      acc.setValueOn(candidates[i], values[i]);
      ++added;
      if (std::abs(values[i]) < frontier_limit) frontier.push_back(candidates[i]);
    }
  }
  return added;
}

using Leaf = FloatTree::LeafNodeType;
constexpr int kDim = static_cast<int>(Leaf::DIM);
static_assert(kDim == 8, "the padded leaf copies assume 8^3 leaves");
constexpr int kPad = kDim + 2;
using PaddedLeaf = float[kPad][kPad][kPad];

/// Copies a leaf's values to pad[1..8]^3 and the adjacent face layers of its six neighbours (their buffers, or
/// the value of the tile there) to the halo, so a 7-point stencil anywhere in the leaf reads plain memory
/// instead of the tree. The halo's edges and corners are not set.
template <class Accessor>
void load_padded(const Leaf& leaf, Accessor& acc, PaddedLeaf& pad) {
  const float* in = leaf.buffer().data();
  for (int x = 0; x < kDim; ++x)
    for (int y = 0; y < kDim; ++y) std::copy_n(in + (x * kDim + y) * kDim, kDim, &pad[x + 1][y + 1][1]);
  const Coord o = leaf.origin();
  for (int side = 0; side < 2; ++side) {
    const int src = side == 0 ? kDim - 1 : 0;  // the neighbour's layer next to this leaf
    const int dst = side == 0 ? 0 : kDim + 1;
    const int step = side == 0 ? -1 : kDim;
    const auto face = [&](const Coord& c, auto&& store) {
      if (const Leaf* nb = acc.probeConstLeaf(c)) {
        const float* nd = nb->buffer().data();
        for (int i = 0; i < kDim; ++i)
          for (int j = 0; j < kDim; ++j) store(i, j, [&](int a, int b, int cc) { return nd[(a * kDim + b) * kDim + cc]; });
      } else {
        const float tile = acc.getValue(c);
        for (int i = 0; i < kDim; ++i)
          for (int j = 0; j < kDim; ++j) store(i, j, [tile](int, int, int) { return tile; });
      }
    };
    face(o.offsetBy(step, 0, 0), [&](int i, int j, auto&& at) { pad[dst][i + 1][j + 1] = at(src, i, j); });
    face(o.offsetBy(0, step, 0), [&](int i, int j, auto&& at) { pad[i + 1][dst][j + 1] = at(i, src, j); });
    face(o.offsetBy(0, 0, step), [&](int i, int j, auto&& at) { pad[i + 1][j + 1][dst] = at(i, j, src); });
  }
}

/// OpenVDB's LevelSetTracker::normalize() with FIRST_BIAS and TVD_RK1 (openvdb/tools/LevelSetTracker.h,
/// Normalizer::eval: a Jacobi sweep phi <- phi - dt S(phi) (|grad phi| - 1), Godunov's upwind |grad phi|^2 from
/// first-order one-sided differences, dt = 0.3 h), followed by its prune() (voxels that reached +-background
/// switched off, then pruneLevelSet). The float arithmetic is the tracker's, operation for operation; what
/// differs is the access: the tracker reads each voxel's 7-point stencil through a tree accessor, here each leaf
/// is copied once with a one-voxel halo (load_padded) and the stencils are read from that copy. The trimming is folded into the last sweep.
void normalize_level_set(FloatGrid& grid, int sweeps) {
  FloatTree& tree = grid.tree();
  const float dx = static_cast<float>(grid.voxelSize()[0]);
  const float dt = dx * 0.3f, inv_dx = 1.0f / dx;
  const float gamma = tree.background();
  const float eps = openvdb::math::Tolerance<float>::value();
  if (sweeps > 0) {
    openvdb::tree::LeafManager<FloatTree> lm(tree, 1);  // buffer 1: the sweep's output (inactive values kept)
    for (int s = 0; s < sweeps; ++s) {
      const bool last = s + 1 == sweeps;
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lm.leafCount(), 8), [&](const auto& r) {
        openvdb::tree::ValueAccessor<const FloatTree> acc(tree);
        alignas(64) PaddedLeaf pad;
        for (std::size_t l = r.begin(); l != r.end(); ++l) {
          Leaf& leaf = lm.leaf(l);
          float* out = lm.getBuffer(l, 1).data();
          load_padded(leaf, acc, pad);
          for (auto it = leaf.getValueMask().beginOn(); it; ++it) {
            const openvdb::Index pos = it.pos();
            const int x = int(pos >> (2 * Leaf::LOG2DIM)) + 1, y = int((pos >> Leaf::LOG2DIM) & (kDim - 1)) + 1,
                      z = int(pos & (kDim - 1)) + 1;
            const float p0 = pad[x][y][z];
            const float xm = p0 - pad[x - 1][y][z], xp = pad[x + 1][y][z] - p0;
            const float ym = p0 - pad[x][y - 1][z], yp = pad[x][y + 1][z] - p0;
            const float zm = p0 - pad[x][y][z - 1], zp = pad[x][y][z + 1] - p0;
            // openvdb::math::GodunovsNormSqrd(p0 > 0, down, up)
            const bool outside = p0 > 0;
            const auto upwind = [outside](float m, float p) {
              const float a = outside ? std::max(m, 0.0f) : std::min(m, 0.0f);
              const float b = outside ? std::min(p, 0.0f) : std::max(p, 0.0f);
              return std::max(a * a, b * b);
            };
            float g2 = upwind(xm, xp);
            g2 += upwind(ym, yp);
            g2 += upwind(zm, zp);
            const float sgn = p0 / (std::sqrt(p0 * p0 + g2) + eps);
            const float v = p0 - dt * sgn * (std::sqrt(g2) * inv_dx - 1.0f);
            if (last && std::abs(v) >= gamma) {
              out[pos] = v < 0 ? -gamma : gamma;
              leaf.setValueOff(pos);  // as the tracker does: the iterator looks for the next bit on after pos
            } else {
              out[pos] = v;
            }
          }
        }
      });
      lm.swapLeafBuffer(1);
    }
  } else {
    // No sweep: only the tracker's trimming.
    openvdb::tree::LeafManager<FloatTree> lm(tree);
    lm.foreach([gamma](Leaf& leaf, std::size_t) {
      for (auto it = leaf.beginValueOn(); it; ++it)
        if (std::abs(*it) >= gamma) leaf.setValueOff(it.pos(), *it < 0 ? -gamma : gamma);
    });
  }
  openvdb::tools::pruneLevelSet(tree);
}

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
  // Progress: 0-10% the forward image, 10-70% the resampling, then renormalisation; the hook runs on this
  // thread only (kernel/progress.hpp).
  kernel::ProgressReporter image_progress(options.progress, sleaves.leafCount(), 0.0, 0.1);
  // Source voxels within 1.5 voxels of the band's edge carry the band's boundary; their images are widened.
  const float edge_value = static_cast<float>((w - 1.5) * source.voxel_size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sleaves.leafCount(), 4), [&](const auto& r) {
    if (image_progress.cancelled()) return;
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
    image_progress.advance(r.size());
  });
  image_progress.throw_if_cancelled();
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
  kernel::ProgressReporter sample_progress(options.progress, tleaves.leafCount(), 0.1, 0.6);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tleaves.leafCount(), 2), [&](const auto& r) {
    if (sample_progress.cancelled()) return;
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
        if (kernel::converged(status[q])) {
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
    sample_progress.advance(r.size());
  });
  sample_progress.throw_if_cancelled();
  result.inverse_failures = failures;
  tbb::combinable<std::vector<Coord>> band_edges;  // voxels with a face neighbour off the band (step 3)
  {
    // grad psi = J^-T grad phi; it is taken by central differences of psi on the target grid itself (O(h^2),
    // and no Jacobian per voxel), one-sided along an axis where one neighbour is off the band (the band's edge,
    // which is where the map compressed it: left unscaled, those values would be distances stretched by
    // 1 / sigma); a voxel with neither neighbour along some axis in the band keeps its value. Results go to an
    // auxiliary buffer (initialised as a copy by the LeafManager) so every difference reads the unscaled values.
    // Neighbours are read from a padded copy of each leaf (load_padded).
    openvdb::tree::LeafManager<FloatTree> lm(target->tree(), 1);
    const FloatTree& tt = target->tree();
    const Mat3 At = map.A.transpose();  // index-space differences -> world gradient
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lm.leafCount(), 4), [&](const auto& r) {
      openvdb::tree::ValueAccessor<const FloatTree> acc(tt);
      std::vector<Coord>& edge = band_edges.local();
      alignas(64) PaddedLeaf pad;
      for (std::size_t l = r.begin(); l != r.end(); ++l) {
        const Leaf& leaf = lm.leaf(l);
        load_padded(leaf, acc, pad);
        float* out = lm.getBuffer(l, 1).data();
        for (auto it = leaf.getValueMask().beginOn(); it; ++it) {
          const openvdb::Index pos = it.pos();
          const int x = int(pos >> (2 * Leaf::LOG2DIM)) + 1, y = int((pos >> Leaf::LOG2DIM) & (kDim - 1)) + 1,
                    z = int(pos & (kDim - 1)) + 1;
          const float v = pad[x][y][z];
          const float nb[3][2] = {{pad[x - 1][y][z], pad[x + 1][y][z]},
                                  {pad[x][y - 1][z], pad[x][y + 1][z]},
                                  {pad[x][y][z - 1], pad[x][y][z + 1]}};
          Vec3 diff;
          bool known = true, edge_noted = false;
          for (int a = 0; a < 3 && known; ++a) {
            const float* n = nb[a];
            const bool lo = std::abs(n[0]) < background, hi = std::abs(n[1]) < background;
            if (!(lo && hi) && !edge_noted) {
              edge.push_back(leaf.offsetToGlobalCoord(pos));
              edge_noted = true;
            }
            if (lo && hi) {
              diff[a] = 0.5 * (double(n[1]) - n[0]);
            } else if (hi) {
              diff[a] = double(n[1]) - v;
            } else if (lo) {
              diff[a] = double(v) - n[0];
            } else {
              known = false;
            }
          }
          if (!known) continue;
          const double gn = (At * diff).norm();
          constexpr double kFlat = 1e-3;  // |grad| of a distance field is ~1; below this the rescale is noise
          if (gn > kFlat)
            out[pos] = static_cast<float>(std::clamp(v / gn, -double(background), double(background)));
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
    // LevelSetTracker's first-order normalisation (normalize_level_set). w - 1 iterations by default: every
    // voxel starts from a first-order distance (one-sided at the band's edge), and on the narrow-band test
    // (h = 1/30) a third iteration moved the zero set slightly more (mean error 4.1e-4 against 3.8e-4) while
    // making |grad| a little more uniform (mean |1 - |grad|| 0.0074 against 0.0090).
    normalize_level_set(*target, options.normalize_iterations >= 0
                                     ? options.normalize_iterations
                                     : std::max(1, static_cast<int>(std::ceil(w)) - 1));
    if (stretch.lo < 1.0) result.band_restored_voxels = restore_band_width(*target, band_edges);
    out = target;
  }
  out->setGridClass(openvdb::GRID_LEVEL_SET);
  out->setName(src.getName());
  if (options.progress && !options.progress(1.0)) throw Cancelled();
  result.solid = make_vdb_solid(out);
  result.target_active_voxels = result.solid->active_voxels();
  result.seconds = elapsed();
  result.seconds_renormalize = result.seconds - result.seconds_topology - result.seconds_values;
  return result;
}
}  // namespace

VdbWarpResult warp_level_set_unchecked(const VdbSolid& source, const kernel::DeformationStack& stack,
                             const VdbWarpOptions& options) {
  try {
    return warp_impl(source, stack, options);
  } catch (const openvdb::Exception& e) {
    throw kernel::InvalidArgument(std::string("level-set warp: OpenVDB refused: ") + e.what());
  }
}

}  // namespace ffd::solids
