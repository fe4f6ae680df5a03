// Blend stage benchmarks (kernel/stages/blend): the forward map of an 8-shape blend of degree 3 on 1M points (the
// posed lattice's batch map: rates in points/s, x_ref against the tricubic reference as in bench_kernel.cpp), the
// cost of forming P(w) = P_base + sum_k w_k dP_k and the posed lattice's nets (items are poses), and the weight-box
// certificate of a 3-shape local blend of degree 3 (items are certificates; `boxes` its sub-boxes of (stu, weights)).
// With FFD_BENCH_SMOKE=1, 10k points.
#include "support/random_lattice.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace ffd::kernel;

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

// A local blend of degree 3 on a general frame: the base and `count` shapes each move the interior control points by
// up to `fraction` of a cell.
BlendStage make_blend(int count, double fraction, std::uint64_t seed,
                      std::optional<std::vector<WeightInterval>> box = std::nullopt) {
  ffd::test::Rng rng(seed);
  const Frame frame = ffd::test::random_frame(rng);
  const Degree d{3, 3, 3};
  const auto layers = ffd::test::uniform_layers(1);
  const BernsteinLattice base = ffd::test::displaced_lattice(rng, frame, d, fraction, layers);
  const BernsteinLattice rest(frame, d);
  std::vector<BlendShape> shapes(count);
  for (BlendShape& s : shapes) {
    const BernsteinLattice moved = ffd::test::displaced_lattice(rng, frame, d, fraction, layers);
    for (int p = 0; p < rest.num_control_points(); ++p)
      s.displacements.push_back(moved.control_points()[p] - rest.control_points()[p]);
  }
  std::vector<double> w(count);
  for (int k = 0; k < count; ++k) w[k] = 1.0 / (k + 2);
  return BlendStage(base, std::move(shapes), std::move(w), std::move(box));
}

const BlendStage& blend8() {
  static const BlendStage b = make_blend(8, 0.04, 81);
  return b;
}

struct Points {
  std::vector<double> in, out;
};

Points& points() {
  static Points p = [] {
    Points q;
    const std::size_t n = smoke() ? 10000 : 1000000;
    ffd::test::Rng rng(82);
    q.in.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x = ffd::test::random_point_in_box(rng, blend8().region());
      for (int c = 0; c < 3; ++c) q.in[3 * i + c] = x[c];
    }
    q.out.assign(3 * n, 0.0);
    return q;
  }();
  return p;
}

void forward_blend8_double(benchmark::State& state) {
  Points& p = points();
  const std::size_t n = p.in.size() / 3;
  const BlendStage& stage = blend8();
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    stage.map(p.in.data(), p.out.data(), n);
    benchmark::DoNotOptimize(p.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  ffd::bench::report_vs_reference(state, double(n), ref);
}

// Re-posing: P(w) formed and the posed lattice's nets and inverse start rebuilt (what an animation frame pays before
// its map).
void pose_blend8(benchmark::State& state) {
  BlendStage stage = blend8();
  std::vector<double> w = stage.weights();
  int frame = 0;
  for (auto _ : state) {
    w[frame % 8] += 1e-3;
    ++frame;
    stage.set_weights(w);
    benchmark::DoNotOptimize(&stage);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void certify_blend_weight_box(benchmark::State& state) {
  static const BlendStage stage =
      make_blend(3, 0.1, 83, std::vector<WeightInterval>{{0.0, 1.0}, {-0.5, 1.0}, {0.0, 1.5}});
  long boxes = 0;
  for (auto _ : state) {
    const WeightBoxCertificate c = certify_weight_box(stage.base(), stage.shapes(), *stage.weight_box());
    if (c.verdict != Verdict::Valid) {
      static std::string why;
      why = "the benchmark blend is not certified over its weight box: " + c.detail;
      state.SkipWithError(why.c_str());
      break;
    }
    boxes = c.boxes_examined;
    benchmark::DoNotOptimize(c.min_det_lower_bound);
  }
  state.counters["boxes"] = static_cast<double>(boxes);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(forward_blend8_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pose_blend8)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(certify_blend_weight_box)->Unit(benchmark::kMillisecond)->UseRealTime();
