// Classification of a deformed solid by pulling points back through the stack (docs/design.md §4): the one loop
// every solid kind's classify_deformed runs. Points are taken in TBB chunks, each chunk goes through the stack's
// batch inverse, a point without a preimage is Outside, and every preimage x is classified by the kind's own
// source test.
#pragma once

#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/solid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <vector>

namespace ffd::solids {

/// `make()` is called once per chunk, on the TBB worker that runs it, and returns the chunk's classifier
/// `f(const Vec3& x, kernel::InverseStatus status) -> PointClass` (so per-thread state such as a grid accessor
/// lives in it). Both run on TBB workers: they must only read shared state.
template <class Make>
void classify_pulled_back(const kernel::DeformationStack& stack, const double* xyz, std::size_t n, std::size_t chunk,
                          PointClass* out, Make&& make) {
  struct Buffers {
    std::vector<double> src;
    std::vector<kernel::InverseStatus> status;
  };
  tbb::enumerable_thread_specific<Buffers> buffers;  // reused across a worker's chunks: no allocation per chunk
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, chunk), [&](const tbb::blocked_range<std::size_t>& r) {
    const std::size_t m = r.size();
    Buffers& b = buffers.local();
    b.src.resize(3 * m);
    b.status.resize(m);
    const std::vector<double>& src = b.src;
    const std::vector<kernel::InverseStatus>& status = b.status;
    stack.inverse(xyz + 3 * r.begin(), b.src.data(), b.status.data(), m);
    auto classify_one = make();
    for (std::size_t q = 0; q < m; ++q) {
      out[r.begin() + q] = kernel::converged(status[q])
                               ? classify_one(Vec3(src[3 * q], src[3 * q + 1], src[3 * q + 2]), status[q])
                               : PointClass::Outside;
    }
  });
}

}  // namespace ffd::solids
