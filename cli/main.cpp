// `ffd`: the command-line program (docs/cli.md). Parses, dispatches to the registered commands and maps
// errors to exit codes: 1 invalid input, 2 usage, 3 the result would be invalid.
#include "common.hpp"
#include "ffd/report/json.hpp"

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

  // With --json anywhere on the command line a failure is also reported on stdout as one error object, unless the
  // command printed its report already (docs/cli.md "Reports").
  const bool json = std::any_of(argv + 1, argv + argc, [](const char* a) { return std::string(a) == "--json"; });
  auto fail = [&](int code, const std::string& line, const std::string& message, const std::string& file, long at) {
    std::cerr << line << "\n";
    if (json && !json_report_printed()) std::cout << error_json(code, message, file, at).dump(2) << "\n";
    std::cout.flush();
    return code;
  };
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
    if (json) std::cout << error_json(kExitUsage, e.what(), "", 0).dump(2) << "\n";
    return kExitUsage;
  } catch (const Failure& e) {
    return fail(e.code(), std::string("ffd: ") + e.what(), e.what(), "", 0);
  } catch (const ffd::io::ParseError& e) {
    return fail(kExitInvalidInput, std::string("ffd: ") + e.what(), e.message(), e.path(), e.line());
  } catch (const ffd::io::IoError& e) {
    return fail(kExitInvalidInput, std::string("ffd: ") + e.what(), e.what(), e.path(), 0);
  } catch (const ffd::kernel::InvalidArgument& e) {
    return fail(kExitInvalidInput, std::string("ffd: invalid input: ") + e.what(), e.what(), "", 0);
  } catch (const std::bad_alloc&) {
    return fail(kExitInvalidInput, "ffd: out of memory", "out of memory", "", 0);
  } catch (const std::exception& e) {
    return fail(kExitInvalidInput, std::string("ffd: error: ") + e.what(), e.what(), "", 0);
  }
  return kExitOk;
}
