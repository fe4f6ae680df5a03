// Which SIMD target the evaluation core (eval.hpp) runs on. The core is compiled for several instruction sets and
// the best one this processor supports is chosen at run time (docs/simd.md). The environment variable
// FFD_SIMD=scalar|sse4|avx2|avx512 (neon on aarch64) forces a lower one, for tests and benchmarks; it is read once,
// before the first evaluation. Names are lower case: "scalar" is the portable baseline (x86-64 SSE2).
#pragma once

#include <string>
#include <vector>

namespace ffd::kernel::bernstein {

/// The target the core's batch paths use now, e.g. "avx512".
std::string simd_target();

/// Targets the core was compiled for that this processor supports, best first (e.g. avx512, avx2, sse4, scalar).
std::vector<std::string> supported_simd_targets();

/// Use `name` (one of supported_simd_targets()) from now on; false, and nothing changed, for any other name.
/// For tests and benchmarks: must not run while another thread evaluates through the core.
bool set_simd_target(const std::string& name);

/// Use the best supported target again (undoes set_simd_target and FFD_SIMD).
void reset_simd_target();

/// What became of FFD_SIMD: empty when unset or applied; otherwise a sentence for a person saying why it was
/// ignored (an unknown name, or a target this processor or build lacks) and which target is used. Library code
/// never prints: the program shows this on stderr.
std::string simd_environment_note();

}  // namespace ffd::kernel::bernstein
