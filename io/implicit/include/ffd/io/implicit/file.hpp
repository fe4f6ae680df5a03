// Implicit-solid descriptions: the JSON format of docs/implicit-format.md, version 1 (nlohmann_json).
//
// A file is {"format": "ffd-implicit", "version": 1, "units": "mm", "solid": NODE}; a NODE is a primitive
// (sphere, box, rounded_box, superellipsoid, cylinder, capsule, torus) or a CSG operation (union, intersection,
// difference) with "children", each optionally placed by "rotate" {"axis", "degrees"} then "translate".
// The reader refuses unknown or duplicate fields, unknown primitives, wrong array lengths and non-finite or
// out-of-range numbers with a message that names the field path ("solid.children[2].radius") and its line.
// Nesting is converted without recursion, so deep CSG trees load safely.
#pragma once

#include "ffd/io/core/solid_options.hpp"
#include "ffd/solids/implicit/solid.hpp"

#include <memory>
#include <string>

namespace ffd::io {

/// The `format` string of an implicit-solid file.
inline constexpr const char* kImplicitFormatName = "ffd-implicit";
/// The only `version` this reader and writer know.
inline constexpr int kImplicitFormatVersion = 1;

/// Parses implicit-solid JSON text; `source_name` stands for the file in messages. Throws ParseError.
solids::ImplicitShape parse_implicit(const std::string& text, const std::string& source_name);

/// Reads an implicit-solid file. Throws IoError when it cannot be read, ParseError when it is malformed.
solids::ImplicitShape read_implicit(const std::string& path);

/// The shape as JSON text (round-trip exact numbers; nested placements are composed into one per node).
/// Throws kernel::InvalidArgument when the expression is nested deeper than kMaxWriteDepth.
std::string implicit_to_json(const solids::ImplicitShape& shape, const std::string& units = "mm");
inline constexpr std::size_t kImplicitMaxWriteDepth = 2000;
/// The deepest JSON nesting the reader accepts (each CSG level is two JSON levels, the node and its children
/// array): far beyond what the writer emits (kImplicitMaxWriteDepth) and the 20000-level trees the iterative
/// reader is tested on, while a hostile depth is refused during parsing, before the document is built (the
/// reader's per-node bookkeeping grows with the depth).
inline constexpr std::size_t kImplicitMaxReadDepth = 65536;

/// Writes the file atomically. Throws IoError naming the path.
void write_implicit(const solids::ImplicitShape& shape, const std::string& path, const std::string& units = "mm");

/// The implicit description as a Solid (for load_solid, io/solid): throws as read_implicit_file.
std::unique_ptr<solids::Solid> load_implicit_solid(const std::string& path, const SolidLoadOptions& options);

}  // namespace ffd::io
