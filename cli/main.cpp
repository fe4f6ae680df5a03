// `ffd`: the command-line program (CLI.md). Parses, dispatches to the registered commands and maps
// errors to exit codes: 1 invalid input, 2 usage, 3 the result would be invalid.
#include "common.hpp"

#include "ffd/io/errors.hpp"
#include "ffd/kernel/types.hpp"

#include <malloc.h>

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>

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
  auto& regs = registrations();
  std::stable_sort(regs.begin(), regs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& r : regs) r.second(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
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
