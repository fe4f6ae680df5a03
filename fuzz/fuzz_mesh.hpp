// The body shared by the mesh-file fuzz targets (one per extension): the bytes are written to a per-process
// temporary file with that extension, then loaded exactly as `ffd mass part.stl` loads a mesh
// (io::load_mesh_solid: CGAL's polygon-soup reader, our checks, repair and validation, the MeshSolid), and
// an accepted solid's mass properties are computed. Refusals must be ParseError or IoError; any other
// exception escaping, a crash or a sanitizer report is a finding.
#pragma once

#include "fuzz_support.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/solid.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace ffd::fuzz {

inline int run_mesh_input(const char* ext, const std::uint8_t* data, std::size_t size) {
  const std::string& path = temp_input_path(ext);
  write_input(path, data, size);
  std::unique_ptr<solids::Solid> solid;
  std::vector<std::string> warnings;
  io::SolidLoadOptions options;
  options.warnings = &warnings;
  try {
    solid = io::load_mesh_solid(path, options);
  } catch (const io::IoError&) {
    return 0;
  }
  solids::MassOptions mo;
  const solids::MassProperties p = solid->mass_properties(kernel::DeformationStack{}, mo);
  // The reader returns closed, outward-oriented solids: a negative or non-finite volume is a finding.
  if (!(p.volume >= 0.0) || !std::isfinite(p.volume)) std::abort();
  return 0;
}

/// Binary STL with the triangle count field made to agree with the length, so that mutations of the
/// facets reach the binary reader instead of being refused as ASCII (bytes past the last whole facet dropped).
inline int run_binary_stl_input(const std::uint8_t* data, std::size_t size) {
  if (size < 84) return 0;
  const std::uint32_t count = static_cast<std::uint32_t>((size - 84) / 50);
  std::vector<std::uint8_t> fixed(data, data + 84 + 50 * static_cast<std::size_t>(count));
  std::memcpy(fixed.data() + 80, &count, 4);
  return run_mesh_input(".stl", fixed.data(), fixed.size());
}

}  // namespace ffd::fuzz
