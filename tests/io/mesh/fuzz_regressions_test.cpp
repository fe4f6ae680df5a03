// Regression tests for what fuzzing found in the mesh loading path (docs/reliability.md): each input under
// tests/data/fuzz-regressions/ once crashed or triggered a sanitizer report; now it must load as the CLI
// loads it (io::load_mesh_solid, what io::load_solid calls for a mesh) and be refused with a ParseError naming the file and the problem.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/solid/file.hpp"

#include <catch2/catch.hpp>

#include <string>
#include <utility>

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

/// Each regression file is refused with a message that starts with its path and contains `expected`.
template <std::size_t N>
void check_refused(const std::pair<const char*, const char*> (&cases)[N]) {
  for (const auto& [name, expected] : cases) {
    const std::string path = kRegressions + name;
    const std::string msg = parse_error_of(path);
    INFO(msg);
    CHECK(msg.find(path) == 0);
    CHECK(msg.find(expected) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("mesh_fuzz_regressions: a mesh with no face left after the repair is refused as empty",
          "[io][mesh_read][fuzz]") {
  // Found by fuzz_mesh_stl and fuzz_mesh_obj: nothing was left after the repair (here: every triangle of a
  // flat tetrahedron has zero area; a mangled OBJ), the empty mesh counted as closed and CGAL's
  // orient_to_bound_a_volume read element 0 of its empty per-shell array.
  const std::string path = kRegressions + "collinear_tetrahedron.off";
  const std::string msg = parse_error_of(path);
  INFO(msg);
  CHECK(msg.find(path + ": empty mesh: ") == 0);
  // The mangled OBJ was empty only because the duplicate-face removal emptied faces (fixed later, see the
  // duplicate-face case below): what is left of it is an open surface, refused as such.
  const std::string obj = kRegressions + "degenerate_faces.obj";
  const std::string obj_msg = parse_error_of(obj);
  INFO(obj_msg);
  CHECK(obj_msg.find(obj + ": not a closed surface: ") == 0);
}

TEST_CASE("mesh_fuzz_regressions: a ply header with a property before any element is refused with its line",
          "[io][mesh_read][fuzz]") {
  // Found by fuzz_mesh_ply: CGAL's PLY header parser appended the property to the last element of an
  // empty list (a write through std::vector::back() of an empty vector).
  const std::string path = kRegressions + "property_before_element.ply";
  const std::string msg = parse_error_of(path);
  INFO(msg);
  // The syntax pass (io/mesh/src/syntax.cpp) now stops this input one line earlier, at the mangled keyword.
  CHECK(msg.find(path + ":3: unexpected 'elemnt' in the PLY header") == 0);
}

TEST_CASE("mesh_fuzz_regressions: the first open findings are refused before CGAL sees them", "[io][mesh_read][fuzz]") {
  // fuzz_mesh_off: CGAL's OFF reader resized a face's index list to the declared count before reading it (an
  // 89-byte file asked for 343 GB); fuzz_mesh_obj: a mangled face reached CGAL's triangulate_faces, which crashed.
  // Both are now stopped by the syntax pass (io/mesh/src/syntax.cpp) with the line named.
  const std::pair<const char*, const char*> cases[] = {
      {"off_huge_face_count.off", ":2: face 0 declares 3 vertices but lists 2"},
      {"obj_triangulate_segv.obj", ":16: face 4: '1v' is not a vertex index"},
      // fuzz_mesh_ply: float32 coordinates near 1e21 were accepted and `ffd mass` printed a volume of -3e27.
      {"ply_huge_coordinates.ply", "beyond the supported coordinate range of +-1e12"},
      // fuzz_mesh_off (deterministic CI run): an STOFF vertex line without its texture pair made CGAL's scanner
      // read out of bounds (ASan SEGV in File_scanner_OFF::scan_texture).
      {"stoff_missing_texture.off", ":2: vertex 0 has 3 values, but a STOFF vertex has 5"}};
  check_refused(cases);
}

TEST_CASE("mesh_fuzz_regressions: colours, integer coordinates and folded faces that crashed CGAL",
          "[io][mesh_read][fuzz]") {
  const std::pair<const char*, const char*> cases[] = {
      // fuzz_mesh_off: a face colour of 3e125 went through static_cast<int> into CGAL's 149-entry colour map
      // (UBSan: index -2147483648 out of bounds). The syntax pass checks colours; this file has an earlier one.
      {"off_colour_index.off", ":15: face 3: colour value '20.5' is out of range (fractions 0 to 1)"},
      // fuzz_mesh_ply: an int16 'z' made CGAL's PLY reader call through a null pointer.
      {"ply_int16_coordinate.ply", ":4: vertex property 'z' must be float or double, not an integer type"},
      // fuzz_mesh_obj: a heptagon with a repeated vertex, flattened onto itself, made CGAL's triangulate_faces
      // write through an unset halfedge (SEGV). The soup is triangulated before the mesh is built now; this one
      // is then simply open.
      {"obj_folded_polygon.obj", "not a closed surface"},
      // fuzz_mesh_obj, fuzz_mesh_off: duplicate faces; the compaction after removing them self-moved (emptied)
      // every polygon before the first duplicate (UBSan: null reference). Both files are simply invalid solids.
      {"obj_duplicate_faces.obj", "non-manifold edges"},
      {"off_duplicate_faces.off", "not a closed surface"},
      // fuzz_mesh_ply (the 600-second round): the out-of-range index 2.2e70 was cast to long long for the message
      // (UBSan: float-cast-overflow in our syntax pass); list lengths are bounded by the line or file first now.
      {"ply_huge_index.ply", ":21: face 1: vertex index 2.22222e+70 is out of range (the file has 8 vertices)"},
      // fuzz_mesh_ply (a 300-second round after that fix): a closed cube whose vertices all lie on the plane
      // x = y (some a denormal off it) was accepted with a volume of -2.7e-18; its sign was rounding noise.
      {"ply_flat_closed.ply", "the surface encloses no volume"}};
  check_refused(cases);
}
