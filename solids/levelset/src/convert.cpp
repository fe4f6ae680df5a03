// Conversions between level sets, implicit solids and triangle meshes with OpenVDB's tools.
//
// implicit -> level set: the narrow band's leaves are found by an octree descent over leaf-aligned blocks in
// index space: a block of side s voxels whose centre has |phi| > L r + (w + 1) h (r its half diagonal) lies
// wholly outside the band and is dropped, so work scales with the surface, not the bounding box. Each voxel of
// the kept leaves takes the first-order distance phi / |grad phi| (exact for the distance primitives away from
// CSG creases); LevelSetTracker then normalises the band (or levelSetRebuild makes it the exact distance to the
// polygonised zero set, several times slower).
// mesh -> level set: meshToLevelSet (world-space points; orientation is ignored by OpenVDB).
// Progress (ffd/kernel/progress.hpp): the hook runs on the calling thread only; the parallel value fill counts
// through a ProgressReporter, and OpenVDB's own checkpoints come through VdbInterrupter, which TBB workers may
// call too (they only read the cancellation flag).
// level set -> mesh: volumeToMesh, whose quads and triangles are wound inward; we split quads along the
// shorter diagonal and reverse every triangle so the result is outward.
#include "ffd/solids/levelset/grid.hpp"

#include "ffd/kernel/progress.hpp"

#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/LevelSetTracker.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <openvdb/util/NullInterrupter.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

namespace ffd::solids {
namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;

void check_options(const LevelSetOptions& o) {
  if (!(o.voxel_size > 0.0) || !std::isfinite(o.voxel_size))
    throw kernel::InvalidArgument("level set: voxel size must be a positive finite number");
  if (!(o.half_width_voxels >= 2.0) || o.half_width_voxels > 64.0)
    throw kernel::InvalidArgument("level set: half width must be between 2 and 64 voxels");
}

/// OpenVDB's interrupter over a ProgressReporter: a checkpoint with a percentage reports offset + span * percent
/// / 100 (never less than before) when it comes from the calling thread; from a TBB worker it only reads whether
/// the hook asked to cancel. Safe to call from any thread.
class VdbInterrupter final : public openvdb::util::NullInterrupter {
 public:
  VdbInterrupter(kernel::ProgressReporter& progress, double offset, double span)
      : progress_(progress), offset_(offset), span_(span), caller_(std::this_thread::get_id()) {}
  bool wasInterrupted(int percent = -1) override {
    if (percent >= 0 && std::this_thread::get_id() == caller_) {
      last_ = std::max(last_, offset_ + span_ * std::min(percent, 100) / 100.0);
      progress_.report(last_);
    }
    return progress_.cancelled();
  }

 private:
  kernel::ProgressReporter& progress_;
  double offset_, span_;
  double last_ = 0.0;  // touched on the calling thread only
  std::thread::id caller_;
};

std::string count_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

namespace {
std::unique_ptr<VdbSolid> implicit_to_level_set_impl(const ImplicitFunction& f, const LevelSetOptions& options) {
  ensure_openvdb_initialized();
  check_options(options);
  // Phases: the descent (serial) up to 5%, the values (parallel, per leaf) up to 70%, the renormalisation.
  constexpr double kDescentEnd = 0.05, kValuesEnd = 0.70;
  kernel::ProgressReporter phases(options.progress, 1);
  phases.report(0.0);
  phases.throw_if_cancelled();
  const double h = options.voxel_size;
  const double w = options.half_width_voxels;
  const float background = static_cast<float>(w * h);
  const Box3 b = f.bounds();
  if (b.empty()) throw kernel::InvalidArgument("level set: the implicit solid is empty");
  // Dense-box guard first (index coordinates must fit), then the band estimate as the descent goes.
  const Vec3 ext = (b.hi - b.lo) / h;
  constexpr double kMaxIndexExtent = 1 << 28;
  if (ext.maxCoeff() > kMaxIndexExtent)
    throw ResourceLimit("level set: voxel size " + count_text(h) + " is too small for a solid " +
                                  count_text((b.hi - b.lo).maxCoeff()) + " across");

  constexpr int kLeaf = 8;
  const int pad = static_cast<int>(std::ceil(w)) + 2;
  auto to_index = [&](double v) { return static_cast<int>(std::floor(v / h)); };
  const Coord lo(to_index(b.lo.x()) - pad, to_index(b.lo.y()) - pad, to_index(b.lo.z()) - pad);
  const Coord hi(to_index(b.hi.x()) + pad + 1, to_index(b.hi.y()) + pad + 1, to_index(b.hi.z()) + pad + 1);
  // Root blocks: cubes of side kLeaf * 2^k covering [lo, hi], aligned to the leaf grid.
  int side = kLeaf;
  while (side < std::max({hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z()}) && side < (1 << 20)) side *= 2;
  auto align = [](int v) { return static_cast<int>(std::floor(v / double(kLeaf))) * kLeaf; };
  struct Block {
    Coord origin;
    int side;
  };
  std::vector<Block> work;
  for (int i = align(lo.x()); i <= hi.x(); i += side)
    for (int j = align(lo.y()); j <= hi.y(); j += side)
      for (int k = align(lo.z()); k <= hi.z(); k += side) work.push_back({Coord(i, j, k), side});
  std::vector<Coord> leaves;
  const double band_margin = (w + 1.0) * h;
  const double limit_leaves = double(options.max_voxels) / (kLeaf * kLeaf * kLeaf) * 4.0;  // band ~ 1/4 of its leaves
  while (!work.empty()) {
    const Block blk = work.back();
    work.pop_back();
    const double half = 0.5 * blk.side;
    const Vec3 c((blk.origin.x() + half - 0.5) * h, (blk.origin.y() + half - 0.5) * h, (blk.origin.z() + half - 0.5) * h);
    const double r = std::sqrt(3.0) * half * h;
    if (std::abs(f.value(c)) > f.lipschitz() * r + band_margin) continue;
    if (blk.side == kLeaf) {
      leaves.push_back(blk.origin);
      if (double(leaves.size()) > limit_leaves)
        throw ResourceLimit("level set: voxel size " + count_text(h) + " would need more than " +
                                      count_text(double(options.max_voxels)) + " narrow-band voxels; choose a larger voxel");
      continue;
    }
    const int s = blk.side / 2;
    for (int q = 0; q < 8; ++q)
      work.push_back({blk.origin.offsetBy((q & 1) * s, ((q >> 1) & 1) * s, ((q >> 2) & 1) * s), s});
  }
  phases.report(kDescentEnd);
  phases.throw_if_cancelled();

  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(h);
  FloatGrid::Ptr grid = FloatGrid::create(background);
  grid->setTransform(xf);
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  {
    openvdb::tree::ValueAccessor<FloatTree> acc(grid->tree());
    for (const Coord& o : leaves) acc.touchLeaf(o);
  }
  openvdb::tree::LeafManager<FloatTree> lm(grid->tree());
  kernel::ProgressReporter values(options.progress, lm.leafCount(), kDescentEnd, kValuesEnd - kDescentEnd);
  // Runs on TBB workers: each leaf is written by one task only; f is read-only; progress is counted atomically.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lm.leafCount(), 4), [&](const auto& r) {
    if (values.cancelled()) return;
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      auto& leaf = lm.leaf(l);
      for (openvdb::Index i = 0; i < FloatTree::LeafNodeType::SIZE; ++i) {
        const Coord c = leaf.offsetToGlobalCoord(i);
        const Vec3 x(c.x() * h, c.y() * h, c.z() * h);
        const double d = std::clamp(f.first_order_distance(x), -double(background), double(background));
        if (std::abs(d) < background)
          leaf.setValueOn(i, static_cast<float>(d));
        else
          leaf.setValueOff(i, static_cast<float>(d));
      }
    }
    values.advance(r.size());
  });
  values.throw_if_cancelled();
  openvdb::tools::pruneLevelSet(grid->tree());
  openvdb::tools::signedFloodFill(grid->tree());
  FloatGrid::Ptr out;
  VdbInterrupter renormalize(phases, kValuesEnd, 1.0 - kValuesEnd);
  if (options.renormalization == Renormalization::Rebuild) {
    const float wf = static_cast<float>(w);
    out = openvdb::tools::levelSetRebuild(*grid, 0.0f, wf, wf, xf.get(),
                                          static_cast<openvdb::util::NullInterrupter*>(&renormalize));
  } else {
    openvdb::tools::LevelSetTracker<FloatGrid> tracker(*grid, &renormalize);
    tracker.setSpatialScheme(openvdb::math::FIRST_BIAS);
    tracker.setTemporalScheme(openvdb::math::TVD_RK1);
    tracker.setNormCount(static_cast<int>(std::ceil(w)));
    tracker.normalize();
    tracker.prune();
    out = grid;
  }
  phases.throw_if_cancelled();  // OpenVDB returns early, with a partial grid, once interrupted
  phases.report(1.0);
  phases.throw_if_cancelled();
  out->setGridClass(openvdb::GRID_LEVEL_SET);
  out->setName("implicit");
  return make_vdb_solid(out);
}

std::unique_ptr<VdbSolid> mesh_to_level_set_impl(const TriangleMesh& mesh, const LevelSetOptions& options) {
  ensure_openvdb_initialized();
  check_options(options);
  kernel::ProgressReporter progress(options.progress, 1);
  progress.report(0.0);
  progress.throw_if_cancelled();
  if (mesh.triangles.empty()) throw kernel::InvalidArgument("level set: the mesh has no triangles");
  const double h = options.voxel_size;
  double area = 0.0;
  Box3 b;
  for (const auto& t : mesh.triangles) {
    for (auto i : t)
      if (i >= mesh.vertices.size()) throw kernel::InvalidArgument("level set: triangle index out of range");
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  }
  for (const Vec3& v : mesh.vertices) b.extend(v);
  const double estimate = estimate_band_voxels(area, h, options.half_width_voxels);
  if (estimate > double(options.max_voxels) || (b.hi - b.lo).maxCoeff() / h > double(1 << 28))
    throw ResourceLimit("level set: voxel size " + count_text(h) + " would make about " + count_text(estimate) +
                                  " narrow-band voxels (limit " + count_text(double(options.max_voxels)) +
                                  "); choose a larger voxel");
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
  std::vector<openvdb::Vec3I> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(h);
  // OpenVDB's checkpoints (30%, 45%, ... 99%) report progress; its TBB workers only poll for cancellation.
  VdbInterrupter interrupter(progress, 0.0, 1.0);
  FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<FloatGrid>(
      static_cast<openvdb::util::NullInterrupter&>(interrupter), *xf, points, tris,
      static_cast<float>(options.half_width_voxels));
  progress.throw_if_cancelled();  // OpenVDB returns early, with a partial grid, once interrupted
  progress.report(1.0);
  progress.throw_if_cancelled();
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->setName("mesh");
  return make_vdb_solid(grid);
}

TriangleMesh level_set_to_mesh_impl(const VdbSolid& solid, double adaptivity) {
  if (!(adaptivity >= 0.0 && adaptivity <= 1.0)) throw kernel::InvalidArgument("level_set_to_mesh: adaptivity must be in [0, 1]");
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(vdb_grid(solid), points, tris, quads, 0.0, adaptivity);
  TriangleMesh out;
  out.vertices.reserve(points.size());
  for (const auto& p : points) out.vertices.emplace_back(p.x(), p.y(), p.z());
  out.triangles.reserve(tris.size() + 2 * quads.size());
  // Reversed winding: OpenVDB's polygons face inward.
  for (const auto& t : tris) out.triangles.push_back({t[0], t[2], t[1]});
  for (const auto& q : quads) {
    const double d02 = (out.vertices[q[0]] - out.vertices[q[2]]).squaredNorm();
    const double d13 = (out.vertices[q[1]] - out.vertices[q[3]]).squaredNorm();
    if (d02 <= d13) {
      out.triangles.push_back({q[0], q[2], q[1]});
      out.triangles.push_back({q[0], q[3], q[2]});
    } else {
      out.triangles.push_back({q[1], q[3], q[2]});
      out.triangles.push_back({q[1], q[0], q[3]});
    }
  }
  return out;
}

}  // namespace

// OpenVDB's exceptions (e.g. an ArithmeticError for a voxel size it cannot represent) become ours here.
std::unique_ptr<VdbSolid> implicit_to_level_set(const ImplicitFunction& f, const LevelSetOptions& options) {
  try {
    return implicit_to_level_set_impl(f, options);
  } catch (const openvdb::Exception& e) {
    throw kernel::InvalidArgument(std::string("level set: OpenVDB refused: ") + e.what());
  }
}

std::unique_ptr<VdbSolid> mesh_to_level_set(const TriangleMesh& mesh, const LevelSetOptions& options) {
  try {
    return mesh_to_level_set_impl(mesh, options);
  } catch (const openvdb::Exception& e) {
    throw kernel::InvalidArgument(std::string("level set: OpenVDB refused: ") + e.what());
  }
}

TriangleMesh level_set_to_mesh(const VdbSolid& solid, double adaptivity) {
  try {
    return level_set_to_mesh_impl(solid, adaptivity);
  } catch (const openvdb::Exception& e) {
    throw kernel::InvalidArgument(std::string("level set to mesh: OpenVDB refused: ") + e.what());
  }
}

}  // namespace ffd::solids
