// Level-set and implicit benchmarks (rates via SetItemsProcessed):
// - classify_vdb_tricubic: 1M random queries in the deformed bounding box of a sphere level set (h = r/100,
//   ~0.75M active voxels) through a tricubic stage: batched inverse map + trilinear distance (queries/s);
//   classify_vdb_source: the same queries without the map;
// - warp_vdb_tricubic: the warp by inverse resampling with LevelSetTracker renormalisation (output active
//   voxels/s; candidate voxels as a counter), warp_vdb_tricubic_rebuild with levelSetRebuild instead;
// - warp_vdb_large: the same warp on a 12M-voxel level set (h = r/400), one iteration: for peak-RSS figures;
// - mass_vdb_tricubic: voxel-quadrature mass properties through the stage (source leaf voxels/s);
// - mass_implicit_tricubic: adaptive octree quadrature of the implicit sphere through the stage to 1e-6
//   (cells/s; the error estimate as a counter).
// The classification and warp rows also report x_ref, their rate over the tricubic reference
// (benchmarks/reference) measured just before, on the same SIMD target.
// With FFD_BENCH_SMOKE=1 the level sets and batches are tiny. Grids, stacks and query buffers are built and
// touched before timing and reused.
#include "support/random_lattice.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/implicit/solid.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace {

using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using namespace ffd::solids;

bool volume_smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

/// A local tricubic lattice on a rotated box around the unit sphere, interior control points moved by up to 30%
/// of a cell (valid; checked once).
const DeformationStack& volume_stack() {
  static const DeformationStack s = [] {
    ffd::test::Rng rng(17);
    const Mat3 R = ffd::test::random_rotation(rng);
    const Mat3 axes = R * (3.2 * Mat3::Identity());
    DeformationStack st;
    st.push_back(std::make_unique<ffd::kernel::BernsteinStage>(
        ffd::test::displaced_lattice(rng, Frame(-0.5 * axes * Vec3::Ones(), axes), {3, 3, 3}, 0.3,
                                     ffd::test::uniform_layers(1))));
    return st;
  }();
  return s;
}

const ImplicitSolid& unit_sphere() {
  static const ImplicitSolid s(ImplicitShape::sphere(1.0));
  return s;
}

/// The unit sphere's level set at voxel 1/cells_per_radius (cached per resolution).
const VdbSolid& sphere_level_set(double cells_per_radius) {
  static std::mutex m;
  static std::map<double, std::unique_ptr<VdbSolid>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[cells_per_radius];
  if (!slot) {
    LevelSetOptions o;
    o.voxel_size = 1.0 / cells_per_radius;
    slot = implicit_to_level_set(unit_sphere().function(), o);
  }
  return *slot;
}

double resolution() { return volume_smoke() ? 12.0 : 100.0; }

/// Random points in the deformed bounding box (touched before timing).
const std::vector<double>& queries() {
  static const std::vector<double> q = [] {
    const std::size_t n = volume_smoke() ? 20000 : 1000000;
    Box3 box;
    for (const Vec3& p : unit_sphere().hull_samples()) box.extend(volume_stack().map(p));
    ffd::test::Rng rng(5);
    std::vector<double> v(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) v[3 * i + a] = ffd::test::uniform(rng, box.lo[a] - 0.1, box.hi[a] + 0.1);
    return v;
  }();
  return q;
}

void classify_vdb(benchmark::State& state, bool through_map) {
  const VdbSolid& ls = sphere_level_set(resolution());
  const std::vector<double>& q = queries();
  const std::size_t n = q.size() / 3;
  std::vector<PointClass> out(n, PointClass::Outside);
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    if (through_map)
      ls.classify_deformed(volume_stack(), q.data(), n, 0.0, out.data());
    else
      ls.classify(q.data(), n, 0.0, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  std::size_t inside = 0;
  for (PointClass c : out) inside += c == PointClass::Inside;
  state.counters["inside_fraction"] = double(inside) / double(n);
  ffd::bench::report_vs_reference(state, double(n), ref);
}

void classify_vdb_tricubic(benchmark::State& state) { classify_vdb(state, true); }
void classify_vdb_source(benchmark::State& state) { classify_vdb(state, false); }

void warp_vdb(benchmark::State& state, double cells_per_radius, Renormalization ren) {
  const VdbSolid& ls = sphere_level_set(cells_per_radius);
  VdbWarpOptions o;
  o.renormalization = ren;
  o.assume_valid = true;  // the warp alone: the certificate has its own benchmarks
  std::size_t out = 0, candidates = 0;
  double topology = 0, values = 0, renormalize = 0;
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    const VdbWarpResult r = warp_level_set(ls, volume_stack(), o);
    out = r.target_active_voxels;
    candidates = r.candidate_voxels;
    topology += r.seconds_topology;
    values += r.seconds_values;
    renormalize += r.seconds_renormalize;
    benchmark::DoNotOptimize(r.solid.get());
  }
  const double it = double(state.iterations());
  state.counters["s_topology"] = topology / it;
  state.counters["s_values"] = values / it;
  state.counters["s_renormalize"] = renormalize / it;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * out));
  state.counters["voxels_in"] = double(ls.active_voxels());
  state.counters["voxels_out"] = double(out);
  state.counters["candidates"] = double(candidates);
  ffd::bench::report_vs_reference(state, double(out), ref);
}

void warp_vdb_tricubic(benchmark::State& state) { warp_vdb(state, resolution(), Renormalization::Tracker); }
void warp_vdb_tricubic_rebuild(benchmark::State& state) { warp_vdb(state, resolution(), Renormalization::Rebuild); }
void warp_vdb_large(benchmark::State& state) {
  warp_vdb(state, volume_smoke() ? 16.0 : 400.0, Renormalization::Tracker);
}

void mass_vdb_tricubic(benchmark::State& state) {
  const VdbSolid& ls = sphere_level_set(resolution());
  MassProperties mp;
  MassOptions options;
  options.assume_valid = true;  // the quadrature alone: the certificate has its own benchmarks
  for (auto _ : state) {
    mp = ls.mass_properties(volume_stack(), options);
    benchmark::DoNotOptimize(mp.volume);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * ls.active_voxels()));
  state.counters["rel_error_estimate"] = mp.error_estimate;
}

void mass_implicit_tricubic(benchmark::State& state) {
  ImplicitQuadratureReport rep;
  MassProperties mp;
  MassOptions options;
  options.assume_valid = true;  // the quadrature alone: the certificate has its own benchmarks
  for (auto _ : state) {
    mp = unit_sphere().mass_properties(volume_stack(), options, &rep);
    benchmark::DoNotOptimize(mp.volume);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * rep.cells_evaluated));
  state.counters["cells"] = double(rep.cells_evaluated);
  state.counters["rel_error_estimate"] = mp.error_estimate;
}

}  // namespace

BENCHMARK(classify_vdb_tricubic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(classify_vdb_source)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(warp_vdb_tricubic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(warp_vdb_tricubic_rebuild)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(warp_vdb_large)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(mass_vdb_tricubic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(mass_implicit_tricubic)->Unit(benchmark::kMillisecond)->UseRealTime();
