// Mesh-solid benchmarks (rates via SetItemsProcessed):
// - mass_deg3_tris: exact volume + centroid + inertia of a 1.3M-triangle sphere under one tricubic stage
//   (triangles/s), and mass_deg3_tris_full_degree, the naive reference that always uses the full exact degree
//   (43 for the second moments) instead of choosing it per triangle from the derivative bounds;
// - classify_mesh_100k: 1M random queries in the bounding box of a 100k-triangle torus (queries/s), in the
//   source and through a tricubic stage (inverse map + source test), and classify_naive_ray_parity, brute-force
//   ray casting on a 1280-triangle sphere;
// - warp_mesh_1m: warping a 1M-triangle torus through a tricubic stage at the default tolerance, with the CGAL
//   checks of the output (seconds, output triangles).
// mass rows also report x_ref, their rate over the tricubic reference (benchmarks/reference) measured just
// before, on the same SIMD target.
// With FFD_BENCH_SMOKE=1 the meshes and batches are tiny. Buffers are allocated and written before timing and
// reused; the classification grid and trees are built before timing (build time is reported as a counter), per
// benchmark call, and freed after it.
#include "support/random_lattice.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

// A local tricubic lattice on a rotated box around [-1.3, 1.3]^3 with interior control points moved by up to
// 30% of a cell: a visible, valid deformation.
DeformationStack tricubic_stack(std::uint64_t seed) {
  ffd::test::Rng rng(seed);
  const Mat3 R = ffd::test::random_rotation(rng);
  const Mat3 axes = R * (3.2 * Mat3::Identity());
  const Frame frame(-0.5 * axes * Vec3::Ones(), axes);
  DeformationStack s;
  s.push_back(std::make_unique<ffd::kernel::BernsteinStage>(
      ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.3, ffd::test::uniform_layers(1))));
  return s;
}

// --- mass -------------------------------------------------------------------------------------------------

void mass_run(benchmark::State& state, int levels, bool adapt) {
  const auto mesh = ffd::solids::sphere_mesh(Vec3(0.05, -0.02, 0.03), 1.0, levels);
  const DeformationStack stack = tricubic_stack(42);
  ffd::solids::MeshMassTuning tuning;
  tuning.adapt_degree = adapt;
  double points = 0.0;
  const double ref = ffd::bench::tricubic_reference().rate();
  // The mass computation alone: the stack's certificate is measured by its own benchmarks.
  ffd::solids::MassOptions options;
  options.assume_valid = true;
  for (auto _ : state) {
    const auto r = ffd::solids::mesh_mass_properties(mesh, stack, options, tuning);
    benchmark::DoNotOptimize(r.properties.volume);
    points = double(r.quadrature_points);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(mesh.triangles.size()));
  state.counters["triangles"] = double(mesh.triangles.size());
  state.counters["points_per_triangle"] = points / double(mesh.triangles.size());
  ffd::bench::report_vs_reference(state, double(mesh.triangles.size()), ref);
}

void mass_deg3_tris(benchmark::State& state) { mass_run(state, smoke() ? 3 : 8, true); }
void mass_deg3_tris_full_degree(benchmark::State& state) { mass_run(state, smoke() ? 2 : 5, false); }
BENCHMARK(mass_deg3_tris)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(mass_deg3_tris_full_degree)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- classification -----------------------------------------------------------------------------------------

struct ClassifyWorkload {
  std::unique_ptr<ffd::solids::MeshSolid> solid;
  DeformationStack stack;
  std::vector<double> points;
  std::vector<ffd::solids::PointClass> out;
  double build_seconds = 0.0;
};

// Built per benchmark call and dropped after it (about 150 MB with the solid's trees and grid), so that it does not
// count in the peak memory of the level-set benchmarks that follow in the same run.
ClassifyWorkload classify_workload() {
  return [] {
    ClassifyWorkload c;
    const int nu = smoke() ? 50 : 500, nv = smoke() ? 20 : 100;  // 2 nu nv triangles: 100k
    c.solid = std::make_unique<ffd::solids::MeshSolid>(ffd::solids::torus_mesh(Vec3(0, 0, 0), 1.0, 0.4, nu, nv));
    c.stack = tricubic_stack(7);
    const std::size_t n = smoke() ? 30000 : 1000000;
    ffd::test::Rng rng(99);
    c.points.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      c.points[3 * i] = ffd::test::uniform(rng, -1.45, 1.45);
      c.points[3 * i + 1] = ffd::test::uniform(rng, -1.45, 1.45);
      c.points[3 * i + 2] = ffd::test::uniform(rng, -0.45, 0.45);
    }
    c.out.assign(n, ffd::solids::PointClass::Outside);
    // Build the trees and the grid outside the timed loop (a batch this large triggers the grid).
    const auto t0 = std::chrono::steady_clock::now();
    c.solid->classify(c.points.data(), n, 1e-4, c.out.data());
    c.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return c;
  }();
}

void classify_mesh_100k(benchmark::State& state) {
  ClassifyWorkload w = classify_workload();
  const std::size_t n = w.out.size();
  for (auto _ : state) {
    w.solid->classify(w.points.data(), n, 1e-4, w.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["triangles"] = double(w.solid->mesh().triangles.size());
  state.counters["first_call_s"] = w.build_seconds;
}

void classify_mesh_100k_deformed(benchmark::State& state) {
  ClassifyWorkload w = classify_workload();
  const std::size_t n = w.out.size();
  for (auto _ : state) {
    w.solid->classify_deformed(w.stack, w.points.data(), n, 1e-4, w.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

// Naive reference: Möller–Trumbore ray parity against every triangle, parallel over points.
void classify_naive_ray_parity(benchmark::State& state) {
  const auto mesh = ffd::solids::sphere_mesh(Vec3(0, 0, 0), 1.0, 3);  // 1280 triangles
  const std::size_t n = smoke() ? 1000 : 20000;
  ffd::test::Rng rng(5);
  std::vector<double> pts(3 * n);
  for (double& v : pts) v = ffd::test::uniform(rng, -1.2, 1.2);
  std::vector<unsigned char> inside(n, 0);
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        inside[i] = ffd::solids::inside_by_ray_parity(mesh, Vec3(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]));
      }
    });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["triangles"] = double(mesh.triangles.size());
}

BENCHMARK(classify_mesh_100k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(classify_mesh_100k_deformed)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(classify_naive_ray_parity)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- warp -----------------------------------------------------------------------------------------------------

void warp_mesh_1m(benchmark::State& state) {
  const int nu = smoke() ? 40 : 1000, nv = smoke() ? 20 : 500;  // 2 nu nv triangles: 1M
  const ffd::solids::MeshSolid solid(ffd::solids::torus_mesh(Vec3(0, 0, 0), 1.0, 0.4, nu, nv));
  const DeformationStack stack = tricubic_stack(11);
  ffd::solids::WarpReport rep;
  for (auto _ : state) {
    const auto r = ffd::solids::warp_mesh(solid, stack);
    rep = r.report;
    if (!rep.ok()) state.SkipWithError(rep.message.c_str());
    benchmark::DoNotOptimize(r.mesh.triangles.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(rep.triangles_in));
  state.counters["triangles_in"] = double(rep.triangles_in);
  state.counters["triangles_out"] = double(rep.triangles_out);
  state.counters["self_intersections"] = double(rep.self_intersections);
}
BENCHMARK(warp_mesh_1m)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
