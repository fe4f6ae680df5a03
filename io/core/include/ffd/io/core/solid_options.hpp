// What a solid reader may be told: shared by every kind's loader (mesh, level set, implicit) and load_solid.
#pragma once

#include <string>
#include <vector>

namespace ffd::io {

struct SolidLoadOptions {
  /// For .vdb: the grid to read (empty: the first float level-set grid).
  std::string grid_name;
  /// For meshes: accept self-intersecting input with a warning instead of refusing it.
  bool allow_self_intersections = false;
  /// Warnings (non-fatal findings) are appended here when non-null.
  std::vector<std::string>* warnings = nullptr;
};

}  // namespace ffd::io
