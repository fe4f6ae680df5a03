// The library from an installed package (examples/cpp/CMakeLists.txt): reads a stack file and a closed mesh,
// certifies the stack for the mesh (every stage's certificate and the mesh inside every global stage's box),
// warps the mesh with adaptive refinement and prints the exact volume of the deformed solid — the image of the
// input solid itself, by the divergence theorem over the original triangles (docs/design.md §5), not the volume of
// the refined tessellation, which is printed beside it.
//
// Usage: warp_volume STACK.json MESH [WARPED_OUT]. Exit 0 on success, 1 when a file cannot be read (the message
// names it and what is wrong where), 2 on a usage error, 3 when the stack is not certified valid for the mesh.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s STACK.json MESH [WARPED_OUT]\n", argv[0]);
    return 2;
  }
  try {
    const ffd::kernel::DeformationStack stack = ffd::io::read_stack(argv[1]);
    ffd::io::MeshReadResult read = ffd::io::read_mesh(argv[2]);
    const ffd::solids::MeshSolid solid(std::move(read.mesh));

    const ffd::solids::SolidValidity validity = ffd::solids::certify_for(stack, &solid);
    std::printf("stages: %zu\n", stack.size());
    std::printf("certificate: %s\n", std::string(ffd::kernel::to_string(validity.verdict)).c_str());
    if (!validity.valid()) {
      std::fprintf(stderr, "warp_volume: %s\n", validity.message(stack).c_str());
      return 3;
    }

    ffd::solids::MassOptions mass_options;
    mass_options.assume_valid = true;  // certified just above
    const ffd::solids::MeshMassReport mass = ffd::solids::mesh_mass_properties(solid.mesh(), stack, mass_options);

    const ffd::solids::WarpResult warped = ffd::solids::warp_mesh(solid, stack);
    if (!warped.report.ok()) {
      std::fprintf(stderr, "warp_volume: the warp failed (%s): %s\n",
                   std::string(ffd::solids::to_string(warped.report.status)).c_str(), warped.report.message.c_str());
      return 3;
    }
    if (argc == 4) ffd::io::write_mesh(argv[3], warped.mesh);

    std::printf("volume before: %.17g\n", solid.volume());
    std::printf("exact volume: %.17g\n", mass.properties.volume);
    std::printf("exact volume error estimate: %.3g\n", mass.properties.error_estimate);
    std::printf("warped mesh: %zu triangles, volume %.17g\n", warped.report.triangles_out, warped.report.volume_mesh);
    return 0;
  } catch (const std::exception& e) {
    // ParseError and IoError name the file (and the line); anything else is a library refusal.
    std::fprintf(stderr, "warp_volume: %s\n", e.what());
    return 1;
  }
}
