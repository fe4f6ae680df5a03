// Shape-by-example benchmarks (kernel/stages/shape_by_example): evaluating the cardinal bases of 6 examples and 2
// pseudo-examples in a 2-D parameter space (items are evaluations, against the naive reference of
// tests/support/reference_cardinal.hpp in the same run: x_ref), and the parameter-box certificate of a local stage of
// degree 3 with 3 examples on one parameter over its whole box (items are certificates; `parameter_boxes` and `boxes`
// its sub-boxes of p and of (stu, weights)).
#include "support/random_lattice.hpp"
#include "support/reference_cardinal.hpp"

#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace {

using namespace ffd::kernel;

struct Bases {
  std::vector<std::vector<double>> examples, pseudo_at, pseudo_w;
  std::vector<PseudoExample> pseudo;
};

const Bases& bases_data() {
  static const Bases b = [] {
    Bases d;
    ffd::test::Rng rng(1711);
    for (int e = 0; e < 6; ++e) d.examples.push_back({ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2)});
    for (int k = 0; k < 2; ++k) {
      const double w = ffd::test::uniform(rng, 0.1, 0.5);
      std::vector<double> ws(6, (1.0 - w) / 5.0);
      ws[k] = w;
      d.pseudo_at.push_back({ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2)});
      d.pseudo_w.push_back(ws);
      d.pseudo.push_back({d.pseudo_at.back(), ws});
    }
    return d;
  }();
  return b;
}

void shape_by_example_weights(benchmark::State& state) {
  const Bases& d = bases_data();
  const CardinalBases bases(d.examples, d.pseudo);
  const ffd::test::ReferenceCardinal ref(d.examples, d.pseudo_at, d.pseudo_w);
  std::vector<std::vector<double>> pts;
  ffd::test::Rng rng(1712);
  for (int i = 0; i < 1024; ++i) pts.push_back({ffd::test::uniform(rng, -2.5, 2.5), ffd::test::uniform(rng, -2.5, 2.5)});
  // The reference's rate, once, in the same run.
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (int rep = 0; rep < 20; ++rep)
    for (const auto& p : pts) sink += ref.weights(p)[0];
  const double ref_rate = 20.0 * pts.size() / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  benchmark::DoNotOptimize(sink);
  for (auto _ : state)
    for (const auto& p : pts) benchmark::DoNotOptimize(bases.weights(p)[0]);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(pts.size()));
  state.counters["ref_per_s"] = ref_rate;
}

void certify_parameter_box_3examples(benchmark::State& state) {
  static const ShapeByExampleStage stage = [] {
    ffd::test::Rng rng(1713);
    const Frame frame = ffd::test::random_frame(rng);
    const Degree deg{3, 3, 3};
    std::vector<ShapeExample> ex;
    for (int e = 0; e < 3; ++e) {
      const BernsteinLattice l = ffd::test::displaced_lattice(rng, frame, deg, 0.15, ffd::test::uniform_layers(1));
      ex.push_back({"e" + std::to_string(e), {static_cast<double>(e)}, l.control_points()});
    }
    return ShapeByExampleStage(frame, deg, {"p"}, ex, {}, {0.5}, std::vector<WeightInterval>{{0.0, 2.0}});
  }();
  ParameterBoxCertificate c;
  for (auto _ : state) {
    c = certify_parameter_box(stage, *stage.parameter_box());
    if (c.verdict != Verdict::Valid) {
      static std::string why;
      why = "the benchmark stage is not certified over its parameter box: " + c.detail;
      state.SkipWithError(why.c_str());
      break;
    }
    benchmark::DoNotOptimize(c.min_det_lower_bound);
  }
  state.counters["parameter_boxes"] = static_cast<double>(c.parameter_boxes);
  state.counters["boxes"] = static_cast<double>(c.boxes_examined);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(shape_by_example_weights)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(certify_parameter_box_3examples)->Unit(benchmark::kMillisecond)->UseRealTime();
