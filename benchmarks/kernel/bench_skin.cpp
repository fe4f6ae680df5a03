// Skin stage benchmarks (rates in points/s via SetItemsProcessed, x_ref against the tricubic reference as in
// bench_kernel.cpp): the forward map of the two-bone elbow by LBS and by DQS on 1M points of a bar 10 long and
// 2 × 2 across whose middle 6 are the band, the rest split between the rigid tails (through the generic TBB batch
// path, one point at a time). forward_lbs2_lattice_double: the same bones and points with a lattice weight field of
// degree (1, 1, 3) over the band's box (values i/3 along the axis: the same linear weights, so the same map), the
// cost of the Bernstein weight field. With FFD_BENCH_SMOKE=1, 10k points.
#include "support/random_lattice.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stages/skin/skin.hpp"
#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include <benchmark/benchmark.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::Bone;
using ffd::kernel::ProfileKind;
using ffd::kernel::SkinMethod;
using ffd::kernel::SkinStage;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

// A tilted frame, so that no coordinate is special.
AxialFrame bar_frame() { return AxialFrame(Vec3(0.2, -0.3, 0.1), Vec3(0.3, 0.2, 1.0), Vec3(1.0, 0.0, -0.1)); }

struct Points {
  std::vector<double> in, out;
};

// n points of the bar d, e in [-1, 1], z in [-2, 8] (band [0, 6]), written before timing.
Points& points() {
  static Points p = [] {
    Points q;
    const std::size_t n = smoke() ? 10000 : 1000000;
    const AxialFrame f = bar_frame();
    ffd::test::Rng rng(37);
    q.in.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x = f.to_world(Vec3(ffd::test::uniform(rng, -1.0, 1.0), ffd::test::uniform(rng, -1.0, 1.0),
                                     ffd::test::uniform(rng, -2.0, 8.0)));
      for (int c = 0; c < 3; ++c) q.in[3 * i + c] = x[c];
    }
    q.out.assign(3 * n, 0.0);
    return q;
  }();
  return p;
}

// Bone 1 turned by 90° about the frame's toward direction through the band's middle, and moved a little.
const SkinStage& elbow(SkinMethod method) {
  static const auto make = [](SkinMethod m) {
    const AxialFrame f = bar_frame();
    Bone b0, b1;
    b1.rotation_degrees = 90.0;
    b1.axis = f.side();
    b1.pivot = f.to_world(Vec3(0, 0, 3));
    b1.translation = Vec3(0.1, 0.0, -0.1);
    return SkinStage(m, std::array<Bone, 2>{b0, b1}, f, TrimProfile(0.0, 6.0, ProfileKind::Linear));
  };
  static const SkinStage lbs = make(SkinMethod::Linear), dqs = make(SkinMethod::DualQuaternion);
  return method == SkinMethod::Linear ? lbs : dqs;
}

// The elbow's bones with its linear weights as a lattice field over the band's box (d, e in [-1, 1], z in [0, 6]).
const ffd::kernel::SkinLatticeStage& lattice_elbow() {
  static const ffd::kernel::SkinLatticeStage s = [] {
    const AxialFrame f = bar_frame();
    const SkinStage& axis = elbow(SkinMethod::Linear);
    ffd::kernel::Mat3 M;
    M.col(0) = 2.0 * f.toward();
    M.col(1) = 2.0 * f.side();
    M.col(2) = 6.0 * f.axis();
    const ffd::kernel::Frame box(f.to_world(Vec3(-1, -1, 0)), M);
    std::vector<double> v;
    for (int i = 0; i <= 1; ++i)
      for (int j = 0; j <= 1; ++j)
        for (int k = 0; k <= 3; ++k) v.insert(v.end(), {1.0 - k / 3.0, k / 3.0});
    return ffd::kernel::SkinLatticeStage(SkinMethod::Linear, {axis.bones()[0], axis.bones()[1]},
                                         ffd::kernel::SkinWeightLattice(box, {1, 1, 3}, 2, v));
  }();
  return s;
}

void forward(benchmark::State& state, const ffd::kernel::Stage& stage) {
  Points& p = points();
  const std::size_t n = p.in.size() / 3;
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    stage.map(p.in.data(), p.out.data(), n);
    benchmark::DoNotOptimize(p.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  ffd::bench::report_vs_reference(state, double(n), ref);
}

void forward_lbs2_double(benchmark::State& state) { forward(state, elbow(SkinMethod::Linear)); }
void forward_dqs2_double(benchmark::State& state) { forward(state, elbow(SkinMethod::DualQuaternion)); }
void forward_lbs2_lattice_double(benchmark::State& state) { forward(state, lattice_elbow()); }

}  // namespace

BENCHMARK(forward_lbs2_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_dqs2_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_lbs2_lattice_double)->Unit(benchmark::kMillisecond)->UseRealTime();
