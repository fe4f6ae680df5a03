// `ffd`: the command-line program (docs/cli.md). Parses, dispatches to the registered commands and maps
// errors to exit codes: 1 invalid input, 2 usage, 3 the result would be invalid.
#include "common.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/kernel/bernstein/simd.hpp"
#include "ffd/kernel/types.hpp"

#include <malloc.h>

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#ifndef FFD_VERSION
#define FFD_VERSION "unknown"
#endif

namespace {

// `ffd --version`: the version and the SIMD target the evaluation core chose at run time (docs/simd.md).
std::string version_text() {
  namespace bz = ffd::kernel::bernstein;
  std::string supported;
  for (const std::string& t : bz::supported_simd_targets()) supported += (supported.empty() ? "" : ", ") + t;
  return std::string("ffd ") + FFD_VERSION + "\nSIMD target: " + bz::simd_target() + " (supported here: " + supported +
         "; FFD_SIMD forces a lower one)";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ffd::cli;
  // Keep freed heap memory for reuse rather than returning it after each large free: the level-set and mesh
  // pipelines free and reallocate buffers between phases, and first-touch page faults are costly on virtual
  // machines (benchmarks/heap_policy.cpp sets the same policy for the benchmarks).
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 1 << 28);
  CLI::App app{"ffd — free-form deformation of solids with certified validity and exact mass properties"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  app.set_version_flag("--version", version_text, "Print the version and the SIMD target in use, then exit");
  // FFD_SIMD naming an unknown target, or one this processor lacks, is ignored: say so once.
  const std::string simd_note = ffd::kernel::bernstein::simd_environment_note();
  if (!simd_note.empty()) std::cerr << "ffd: " << simd_note << "\n";
  auto& regs = registrations();
  std::stable_sort(regs.begin(), regs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& r : regs) r.second(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Usage errors: CLI11 prints the message; our contract says exit 2.
    app.exit(e);
    return kExitUsage;
  } catch (const Failure& e) {
    std::cerr << "ffd: " << e.what() << "\n";
    return e.code();
  } catch (const ffd::io::IoError& e) {
    std::cerr << "ffd: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const ffd::kernel::InvalidArgument& e) {
    std::cerr << "ffd: invalid input: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "ffd: out of memory\n";
    return kExitInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "ffd: error: " << e.what() << "\n";
    return kExitInvalidInput;
  }
  return kExitOk;
}
