// Regression tests for what fuzzing found in the mesh loading path (docs/reliability.md): each input under
// tests/data/fuzz-regressions/ once crashed or triggered a sanitizer report; now it must load as the CLI
// loads it (io::load_mesh_solid, what io::load_solid calls for a mesh) and be refused with a ParseError naming the file and the problem.
#include "ffd/io/errors.hpp"
#include "ffd/io/solid_file.hpp"

#include <catch2/catch.hpp>

#include <string>

namespace {

const std::string kRegressions = std::string(FFD_TEST_DATA_DIR) + "/fuzz-regressions/";

std::string parse_error_of(const std::string& path) {
  try {
    ffd::io::load_mesh_solid(path, {});
  } catch (const ffd::io::ParseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("mesh_fuzz_regressions: a closed mesh whose every triangle has zero area is refused as empty",
          "[io][mesh_read][fuzz]") {
  // Found by fuzz_mesh_stl and fuzz_mesh_obj: after the zero-area triangles were dropped nothing was left,
  // the empty mesh counted as closed and CGAL's orient_to_bound_a_volume read past its zero-shell arrays.
  for (const char* name : {"collinear_tetrahedron.off", "degenerate_faces.obj"}) {
    const std::string path = kRegressions + name;
    const std::string msg = parse_error_of(path);
    INFO(msg);
    CHECK(msg.find(path + ": empty mesh: every triangle has zero area") == 0);
  }
}
