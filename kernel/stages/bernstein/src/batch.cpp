// Batch paths of a Bernstein lattice: the forward map and the precompute/apply binding. The arithmetic is the
// evaluation core's (bernstein/eval.hpp): this file only splits the points into ranges for TBB's workers and hands
// each range to the core with the lattice's lane-major net, built once per edit. Nothing here allocates per call
// except the binding's own arrays at bind time.
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>

namespace ffd::kernel {

namespace {

// Points per unit of work handed to one TBB task at a time: 64 points (a whole number of vectors on every target),
// at least 64 units per task so that the scheduling cost stays below a percent of the work.
constexpr std::size_t kUnit = 64;
constexpr std::size_t kUnitsPerTask = 64;
// Binding blocks per task, for the same reason.
constexpr std::size_t kBlocksPerTask = 256;

}  // namespace

template <class T>
void BernsteinLattice::map(const T* xyz_in, T* xyz_out, std::size_t n) const {
  const bernstein::NetView<T>& net = lane_net<T>().view();
  const std::size_t units = (n + kUnit - 1) / kUnit;
  // Called from TBB workers: the net is read-only and each range writes its own points.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, units, kUnitsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      const std::size_t first = r.begin() * kUnit;
                      const std::size_t last = std::min(n, r.end() * kUnit);
                      bernstein::map_world(net, xyz_in + 3 * first, xyz_out + 3 * first, last - first);
                    });
}

// ---- LatticeBinding ----------------------------------------------------------------------------------------------

template <class T>
LatticeBinding<T>::LatticeBinding(const BernsteinLattice& lattice, const T* xyz, std::size_t n)
    : frame_(lattice.frame()), degree_(lattice.degree()), n_(n) {
  constexpr std::size_t B = bernstein::kBindBlock;
  const std::size_t blocks = (n + B - 1) / B;
  const std::size_t rows = static_cast<std::size_t>(degree_[0] + degree_[1] + degree_[2] + 4);
  rest_.assign(3 * blocks * B, T(0));
  std::copy(xyz, xyz + 3 * n, rest_.begin());
  bases_.assign(blocks * rows * B, T(0));
  const bernstein::NetView<T>& net = lattice.lane_net<T>().view();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, kBlocksPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      const std::size_t first = r.begin() * B;
                      const std::size_t count = std::min(n, r.end() * B) - first;
                      bernstein::bind_bases(net, xyz + 3 * first, count, &bases_[r.begin() * rows * B]);
                    });
}

template <class T>
void LatticeBinding<T>::apply(const BernsteinLattice& lattice, T* out) const {
  if (lattice.degree() != degree_ || lattice.frame().origin() != frame_.origin() ||
      lattice.frame().axes() != frame_.axes())
    throw InvalidArgument("LatticeBinding::apply: lattice frame or degree differs from the one bound");
  constexpr std::size_t B = bernstein::kBindBlock;
  const std::size_t whole = n_ / B, blocks = (n_ + B - 1) / B;
  const std::size_t rows = static_cast<std::size_t>(degree_[0] + degree_[1] + degree_[2] + 4);
  const bernstein::NetView<T>& net = lattice.lane_net<T>().view();
  // Called from TBB workers: the binding and the net are read-only, each range writes its own points.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, whole, kBlocksPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      bernstein::apply_bound(net, &bases_[r.begin() * rows * B], &rest_[3 * r.begin() * B],
                                             r.size(), out + 3 * r.begin() * B);
                    });
  if (whole < blocks) {
    // The last, partial block through a buffer on the stack.
    alignas(64) T buf[3 * B];
    bernstein::apply_bound(net, &bases_[whole * rows * B], &rest_[3 * whole * B], 1, buf);
    std::memcpy(out + 3 * whole * B, buf, sizeof(T) * 3 * (n_ - whole * B));
  }
}

template class LatticeBinding<float>;
template class LatticeBinding<double>;

template void BernsteinLattice::map<float>(const float*, float*, std::size_t) const;
template void BernsteinLattice::map<double>(const double*, double*, std::size_t) const;

}  // namespace ffd::kernel
