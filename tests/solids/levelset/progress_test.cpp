// The progress contract (kernel/include/ffd/kernel/progress.hpp): a long operation calls its ProgressFn only
// from the thread that started it — never from a TBB worker, never concurrently — with fractions that never
// go down, and returning false cancels it (Cancelled). Checked on the parallel paths: level-set mass, level-set
// warp and mesh mass through a tricubic stack, with TBB running on every core.
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/progress.hpp"
#include "ffd/solids/implicit/solid.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/levelset/grid.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <thread>

using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::ProgressFn;
using ffd::kernel::Vec3;
using namespace ffd::solids;

namespace {

// Records every call: the thread, whether two calls overlapped, and whether a fraction went down.
struct Recorder {
  std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> calls{0}, foreign{0}, overlaps{0}, decreases{0}, inside{0};
  double last = -1.0;
  int cancel_after = -1;  // return false on this call (0-based); -1 never

  ProgressFn hook() {
    return [this](double f) {
      if (inside.fetch_add(1) != 0) ++overlaps;
      if (std::this_thread::get_id() != caller) ++foreign;
      if (f < last) ++decreases;
      last = f;
      // A little work inside the hook widens the window in which a concurrent call would overlap.
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      const int n = calls++;
      --inside;
      return cancel_after < 0 || n < cancel_after;
    };
  }
  void check() const {
    CHECK(calls > 0);
    CHECK(foreign == 0);
    CHECK(overlaps == 0);
    CHECK(decreases == 0);
  }
};

DeformationStack tricubic_stack() {
  ffd::test::Rng rng(77);
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(
      ffd::test::displaced_lattice(rng, Frame::axis_aligned(Vec3(-1.5, -1.5, -1.5), Vec3(1.5, 1.5, 1.5)), {3, 3, 3},
                                   0.15, ffd::test::uniform_layers(1)),
      "local"));
  REQUIRE(s.certify().verdict == ffd::kernel::Verdict::Valid);
  return s;
}

std::unique_ptr<VdbSolid> sphere(double voxel) {
  LevelSetOptions o;
  o.voxel_size = voxel;
  return implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(1.0)), o);
}

}  // namespace

TEST_CASE("progress: ProgressReporter forwards only on the calling thread, and counts every worker", "[solids][progress]") {
  Recorder rec;
  const ProgressFn fn = rec.hook();
  ffd::kernel::ProgressReporter reporter(fn, 100000);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, 100000, 64), [&](const auto& r) { reporter.advance(r.size()); });
  reporter.report(1.0);
  rec.check();
  CHECK(rec.last == 1.0);
}

TEST_CASE("progress: level-set mass calls its hook from one thread, in order, and cancels", "[solids][progress]") {
  const auto ls = sphere(0.02);
  const DeformationStack stack = tricubic_stack();
  Recorder rec;
  MassOptions o;
  o.progress = rec.hook();
  (void)ls->mass_properties(stack, o);
  rec.check();

  Recorder stop;
  stop.cancel_after = 0;
  o.progress = stop.hook();
  CHECK_THROWS_AS(ls->mass_properties(stack, o), ffd::kernel::Cancelled);
  CHECK(stop.foreign == 0);
}

TEST_CASE("progress: level-set warp calls its hook from one thread, in order, and cancels", "[solids][progress]") {
  const auto ls = sphere(0.03);
  const DeformationStack stack = tricubic_stack();
  Recorder rec;
  VdbWarpOptions o;
  o.progress = rec.hook();
  const VdbWarpResult w = warp_level_set(*ls, stack, o);
  REQUIRE(w.solid);
  rec.check();
  CHECK(rec.last == 1.0);

  Recorder stop;
  stop.cancel_after = 0;
  o.progress = stop.hook();
  CHECK_THROWS_AS(warp_level_set(*ls, stack, o), ffd::kernel::Cancelled);
  CHECK(stop.foreign == 0);
}

TEST_CASE("progress: mesh mass calls its hook from one thread, in order, and cancels", "[solids][progress]") {
  const TriangleMesh mesh = sphere_mesh(Vec3::Zero(), 1.0, 5);
  const DeformationStack stack = tricubic_stack();
  Recorder rec;
  MassOptions o;
  o.progress = rec.hook();
  (void)mesh_mass_properties(mesh, stack, o);
  rec.check();

  Recorder stop;
  stop.cancel_after = 0;
  o.progress = stop.hook();
  CHECK_THROWS_AS(mesh_mass_properties(mesh, stack, o), ffd::kernel::Cancelled);
  CHECK(stop.foreign == 0);
}

TEST_CASE("progress: conversions to level sets call their hook from one thread, in order, and cancel",
          "[solids][progress]") {
  const ImplicitFunction f(ImplicitShape::sphere(1.0));
  const TriangleMesh mesh = sphere_mesh(Vec3::Zero(), 1.0, 5);
  for (const Renormalization ren : {Renormalization::Tracker, Renormalization::Rebuild}) {
    Recorder rec;
    LevelSetOptions o;
    o.voxel_size = 0.02;
    o.renormalization = ren;
    o.progress = rec.hook();
    REQUIRE(implicit_to_level_set(f, o));
    rec.check();
    CHECK(rec.last == 1.0);
  }
  {
    Recorder rec;
    LevelSetOptions o;
    o.voxel_size = 0.02;
    o.progress = rec.hook();
    REQUIRE(mesh_to_level_set(mesh, o));
    rec.check();
    CHECK(rec.last == 1.0);
  }
  // Cancelled at the first call, and in a later phase (the value fill of the implicit, OpenVDB's checkpoints of
  // the mesh conversion).
  for (const int after : {0, 2}) {
    Recorder stop;
    stop.cancel_after = after;
    LevelSetOptions o;
    o.voxel_size = 0.02;
    o.progress = stop.hook();
    CHECK_THROWS_AS(implicit_to_level_set(f, o), ffd::kernel::Cancelled);
    CHECK(stop.foreign == 0);
    Recorder stop_mesh;
    stop_mesh.cancel_after = after;
    o.progress = stop_mesh.hook();
    CHECK_THROWS_AS(mesh_to_level_set(mesh, o), ffd::kernel::Cancelled);
    CHECK(stop_mesh.foreign == 0);
  }
}
