// Runs a test body once per SIMD target of the evaluation core that this processor supports (kernel
// bernstein/simd.hpp), restoring the best target afterwards even when the body fails.
#pragma once

#include "ffd/kernel/bernstein/simd.hpp"

#include <catch2/catch.hpp>

#include <string>

namespace ffd::test {

/// Calls body(target_name) with the core forced to each supported target in turn (best first).
template <class Body>
void for_each_simd_target(const Body& body) {
  namespace bz = ffd::kernel::bernstein;
  struct Restore {
    ~Restore() { bz::reset_simd_target(); }
  } restore;
  const auto targets = bz::supported_simd_targets();
  REQUIRE(!targets.empty());
  for (const std::string& target : targets) {
    REQUIRE(bz::set_simd_target(target));
    REQUIRE(bz::simd_target() == target);
    INFO("SIMD target " << target);
    body(target);
  }
}

}  // namespace ffd::test
