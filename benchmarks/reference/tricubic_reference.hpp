// The hand-vectorised tricubic reference every benchmark reports its rate against (issue: same-run ratios): the
// forward map of a degree-3 lattice with every control point moved, written as a plain loop across points with one
// point per lane (Highway operations; degree fixed at 3, bases in closed form, full 64-point contraction),
// compiled for each SIMD target and run on the one the evaluation core uses (FFD_SIMD applies to both). TBB
// spreads the points over the cores as the kernel does.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace ffd::bench {

class TricubicReference {
 public:
  /// A general-frame degree-3 lattice with every control point displaced by 8% of a cell. Its points are n random
  /// points in the box (1M; 10k under FFD_BENCH_SMOKE), made when a pass needs them.
  TricubicReference();
  /// Points/s of the reference now: the median of `repetitions` timed passes over the points. The points and their
  /// images (48 MB) are freed afterwards, unless run() made them, so that they do not count in the peak memory of
  /// the benchmarks that follow.
  double rate(int repetitions = 7);
  /// One pass: out = F(in) for the stored points, which stay (for checking the reference against the kernel).
  void run();
  const std::vector<double>& input() const { return in_; }
  const std::vector<double>& output() const { return out_; }
  const kernel::BernsteinLattice& lattice() const { return *lattice_; }

 private:
  std::unique_ptr<kernel::BernsteinLattice> lattice_;
  void make_points();
  void pass();
  std::vector<double> in_, out_;
  bool keep_points_ = false;
  double net_[3 * 64];
  double origin_[3], minv_[9];
};

/// The process-wide reference (built on first use).
TricubicReference& tricubic_reference();

/// Sets counter "x_ref" = the benchmark's items/s over the reference's rate measured just before (same run,
/// adjacent in time, so machine load affects both alike), and "ref_Mps" = that reference rate in M points/s.
/// Call after the timing loop, with the items processed per iteration.
void report_vs_reference(benchmark::State& state, double items_per_iteration, double reference_rate);

}  // namespace ffd::bench
