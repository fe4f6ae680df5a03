// Edit benchmarks (items are solves): `drag` of 16 source/target pairs through a degree-5 local lattice (one rest
// layer: 64 free control points, 192 unknowns, 48 constraints), the whole kernel::drag (the least-norm solve and the
// path certificate of the move); the path certificate alone; and the textbook reference of the solve, the
// pseudo-inverse by a full SVD (Eigen's JacobiSVD) of B built from the literal Bernstein formulas of
// tests/support/reference_ffd. The sources are spread through the box, the targets a smooth field of up to 3% of the box away.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/bernstein/edit.hpp"

#include <Eigen/Dense>
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace ffd::kernel;

struct DragCase {
  DeformationStack stack;
  std::vector<DragPair> pairs;
  BernsteinLattice target_lattice{Frame(), {1, 1, 1}};
};

const DragCase& drag_case() {
  static const DragCase c = [] {
    DragCase d;
    ffd::test::Rng rng(16);
    const Frame frame = ffd::test::random_frame(rng);
    d.stack.push_back(std::make_unique<BernsteinStage>(BernsteinLattice(frame, {5, 5, 5})));
    for (int i = 0; i < 16; ++i) {
      const Vec3 stu(ffd::test::uniform(rng, 0.2, 0.8), ffd::test::uniform(rng, 0.2, 0.8), ffd::test::uniform(rng, 0.2, 0.8));
      // A smooth field (what a designer's targets describe), up to 3% of the box.
      const double pi = 3.141592653589793;
      const Vec3 move = 0.03 * Vec3(std::sin(pi * stu.y()) * std::sin(pi * stu.z()), std::sin(pi * stu.x()) * std::cos(pi * stu.z()),
                                    std::sin(pi * stu.x()) * std::sin(pi * stu.y()));
      d.pairs.push_back({frame.to_world(stu), frame.to_world(stu + move)});
    }
    const EditResult r = drag(d.stack, 0, d.pairs);
    d.target_lattice = dynamic_cast<const BernsteinStage&>(r.stack.stage(0)).lattice();
    return d;
  }();
  return c;
}

void drag_16_targets(benchmark::State& state) {
  const DragCase& c = drag_case();
  for (auto _ : state) {
    EditResult r = drag(c.stack, 0, c.pairs);
    if (r.path.verdict != Verdict::Valid || !r.solvable) {
      static std::string why;
      why = "the benchmark drag is not a certified, solvable move: " + r.path.detail +
            (r.solvable ? "" : "; not solvable");
      state.SkipWithError(why.c_str());
      break;
    }
    benchmark::DoNotOptimize(r.delta.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void certify_path_16_targets(benchmark::State& state) {
  const DragCase& c = drag_case();
  const BernsteinLattice& from = dynamic_cast<const BernsteinStage&>(c.stack.stage(0)).lattice();
  long boxes = 0;
  for (auto _ : state) {
    const PathCertificate p = certify_path(from, c.target_lattice);
    boxes = p.boxes_examined;
    benchmark::DoNotOptimize(p.t_star);
  }
  state.counters["boxes"] = static_cast<double>(boxes);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void drag_16_targets_reference(benchmark::State& state) {
  const DragCase& c = drag_case();
  const BernsteinLattice& L = dynamic_cast<const BernsteinStage&>(c.stack.stage(0)).lattice();
  const ffd::test::ReferenceLattice ref(L);
  const FreePoints fp = free_control_points(L);
  const int n = static_cast<int>(c.pairs.size()), f = static_cast<int>(fp.indices.size());
  const Degree& d = L.degree();
  for (auto _ : state) {
    Eigen::MatrixXd B(n, f), dQ(n, 3);
    for (int i = 0; i < n; ++i) {
      const Vec3 stu = ref.local(c.pairs[i].from);
      for (int k = 0; k < f; ++k) {
        const int idx = fp.indices[k];
        const int kk = idx % (d[2] + 1), jj = (idx / (d[2] + 1)) % (d[1] + 1), ii = idx / ((d[2] + 1) * (d[1] + 1));
        auto bern = [](int deg, int j, double t) { return binomial(deg, j) * std::pow(t, j) * std::pow(1 - t, deg - j); };
        B(i, k) = bern(d[0], ii, stu.x()) * bern(d[1], jj, stu.y()) * bern(d[2], kk, stu.z());
      }
      dQ.row(i) = (c.pairs[i].to - ref.map(c.pairs[i].from)).transpose();
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd X = svd.solve(dQ);
    benchmark::DoNotOptimize(X.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(drag_16_targets)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(certify_path_16_targets)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(drag_16_targets_reference)->Unit(benchmark::kMillisecond)->UseRealTime();
