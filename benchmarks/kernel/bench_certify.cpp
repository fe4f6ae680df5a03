// Certificate benchmarks of bench_kernel (docs/certificates.md): the edits CAD users make with one global
// lattice, decided by the boundary-embedding rule, and a population of random global lattices.
//   certify_bend90        a bar 10 x 1 x 1, degree (6,1,1), bent 90 degrees      items: certificates
//   certify_bend330       the same bar bent 330 degrees (its ends 30 degrees apart)
//   certify_twist180      a bar 1 x 1 x 10, degree (1,1,8), twisted 180 degrees
//   certify_twist720      the same bar twisted 720 degrees
//   certify_random_global 64 random global lattices (degrees 1..4, every control point displaced by up to
//                         0.3 cell: where the near-affine rule mostly fails); items: certificates
// Counters: pairs and patches of the boundary-embedding rule (per certificate), decided (fraction of the
// random population that is not undecided).
#include "support/bent_lattices.hpp"
#include "support/random_lattice.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::ValidityReport;
using ffd::kernel::Verdict;

void certify_one(benchmark::State& state, const BernsteinLattice& lattice) {
  const BernsteinStage stage(lattice);
  ValidityReport report;
  for (auto _ : state) {
    report = stage.certify();
    benchmark::DoNotOptimize(report.min_det_lower_bound);
  }
  if (report.verdict != Verdict::Valid) state.SkipWithError("the family case was expected to certify valid");
  state.counters["pairs"] = static_cast<double>(report.patch_pairs_examined);
  state.counters["patches"] = static_cast<double>(report.patches_examined);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void certify_bend90(benchmark::State& state) { certify_one(state, ffd::test::bent_bar(90.0)); }
void certify_bend330(benchmark::State& state) { certify_one(state, ffd::test::bent_bar(330.0)); }
void certify_twist180(benchmark::State& state) { certify_one(state, ffd::test::twisted_bar(180.0)); }
void certify_twist720(benchmark::State& state) { certify_one(state, ffd::test::twisted_bar(720.0)); }

void certify_random_global(benchmark::State& state) {
  ffd::test::Rng rng(20261217u);
  std::vector<BernsteinStage> stages;
  for (int q = 0; q < 64; ++q)
    stages.emplace_back(ffd::test::random_global_lattice(rng, ffd::test::random_frame(rng),
                                                         ffd::test::random_degree(rng, 1, 4), 0.3));
  long decided = 0, total = 0;
  for (auto _ : state) {
    for (const BernsteinStage& s : stages) {
      const ValidityReport r = s.certify();
      decided += r.verdict != Verdict::Undecided;
      ++total;
      benchmark::DoNotOptimize(r.min_det_lower_bound);
    }
  }
  state.counters["decided"] = total ? static_cast<double>(decided) / total : 0.0;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(stages.size()));
}

}  // namespace

BENCHMARK(certify_bend90)->Unit(benchmark::kMicrosecond);
BENCHMARK(certify_bend330)->Unit(benchmark::kMicrosecond);
BENCHMARK(certify_twist180)->Unit(benchmark::kMicrosecond);
BENCHMARK(certify_twist720)->Unit(benchmark::kMicrosecond);
BENCHMARK(certify_random_global)->Unit(benchmark::kMillisecond);
