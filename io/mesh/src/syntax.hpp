// A strict syntax pass over mesh files (STL ASCII and binary, OFF, OBJ, PLY) that runs before CGAL's readers:
// it names the line (or the triangle, vertex or face of a binary file) and what is wrong there, and it checks
// every declared count against the bytes the file actually holds before anything is allocated. CGAL's readers
// give up silently or read garbage on such files; after this pass they only meet well-formed input.
#pragma once

#include "sniff.hpp"

#include <string>

namespace ffd::io::detail {

/// What the syntax pass learnt about the file.
struct MeshSyntax {
  /// For STL: true when the file is a binary STL (its size matches its declared triangle count, or it is not
  /// ASCII).
  bool binary_stl = false;
};

/// Checks the file's syntax in the grammar of `format` (choose_mesh_format's: any STL, OFF, OBJ or PLY; other
/// formats have no pass here); `size` is the file size in bytes.
/// Throws ParseError "PATH:LINE: what" (or "PATH: what, where" for binary data) on the first problem:
/// a truncated file, a count that disagrees with the file size or with what follows, a token that is not a
/// number, a non-finite coordinate, a face index out of range, an unsupported header or property.
MeshSyntax check_mesh_syntax(const std::string& path, MeshFormat format, long long size);

}  // namespace ffd::io::detail
