// The generic defaults of the Stage interface (stage.hpp): batches through the one-point methods, in TBB chunks.
#include "ffd/kernel/stage.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ffd::kernel {
namespace {
constexpr std::size_t kChunk = 1024;
}  // namespace

void Stage::map(const double* in, double* out, std::size_t n) const {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 y = map(Vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
      out[3 * i] = y.x();
      out[3 * i + 1] = y.y();
      out[3 * i + 2] = y.z();
    }
  });
}

void Stage::map(const float* in, float* out, std::size_t n) const {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk), [&](const tbb::blocked_range<std::size_t>& r) {
    std::array<double, 3 * kChunk> buf;
    for (std::size_t b = r.begin(); b < r.end(); b += kChunk) {
      const std::size_t m = std::min(kChunk, r.end() - b);
      for (std::size_t k = 0; k < 3 * m; ++k) buf[k] = in[3 * b + k];
      for (std::size_t i = 0; i < m; ++i) {
        const Vec3 y = map(Vec3(buf[3 * i], buf[3 * i + 1], buf[3 * i + 2]));
        for (int c = 0; c < 3; ++c) out[3 * (b + i) + c] = static_cast<float>(y[c]);
      }
    }
  });
}

void Stage::inverse(const double* in, double* out, InverseStatus* status, std::size_t n,
                    const InverseOptions& options) const {
  // Progress counts points; the hook runs on this thread only (ProgressReporter).
  ProgressReporter progress(options.progress, n);
  const bool report = static_cast<bool>(options.progress);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk / 4), [&](const tbb::blocked_range<std::size_t>& r) {
    if (report && progress.cancelled()) return;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const InverseResult res = inverse(Vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2]), options);
      const bool found = converged(res.status);
      for (int c = 0; c < 3; ++c) out[3 * i + c] = found ? res.point[c] : std::numeric_limits<double>::quiet_NaN();
      if (status) status[i] = res.status;
    }
    if (report) progress.advance(r.size());
  });
  progress.throw_if_cancelled();
  progress.report(1.0);
  progress.throw_if_cancelled();
}

}  // namespace ffd::kernel
