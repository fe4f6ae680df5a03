// Points files (docs/cli.md): one point per line (pairs files: two points per line), `x y z` separated by spaces, tabs or commas; `#` starts a
// comment that runs to the end of the line; blank lines are skipped. Coordinates are in model units.
// The writer prints shortest round-trip decimals, so reading back a written file gives the same doubles.
#pragma once

#include "ffd/io/core/text.hpp"  // append_round_trip, the form the writer prints (and callers that print points)
#include "ffd/kernel/types.hpp"

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace ffd::io {

/// Reads a points file into an n×3 row-major batch. Throws IoError when it cannot be read, ParseError
/// "PATH:LINE: ..." for a line that is not three finite numbers (or has an empty field between commas).
kernel::PointsN3<double> read_points(const std::string& path);

/// Same from a stream (e.g. std::cin); `source_name` stands for the file in messages ("<stdin>").
kernel::PointsN3<double> read_points(std::istream& in, const std::string& source_name);

/// Pairs of points, one per row: x y z x' y' z' (a point and where it should go: `ffd lattice drag --pairs`).
using PointPairs = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// Reads a pairs file: the points file's syntax with six numbers per line. Throws as read_points. `lines`, when not
/// null, receives the line number of each pair (for messages about a pair).
PointPairs read_point_pairs(const std::string& path, std::vector<long>* lines = nullptr);
PointPairs read_point_pairs(std::istream& in, const std::string& source_name, std::vector<long>* lines = nullptr);

/// Writes n points (row-major xyz, 3n values) as "x y z" lines with round-trip precision. NaN prints as
/// "nan". Sets the stream's failbit on a write error (the caller checks the stream).
void write_points(std::ostream& out, const double* xyz, std::size_t n);

/// Writes a points file atomically; throws IoError naming the path on failure (the target is then untouched).
void write_points(const std::string& path, const double* xyz, std::size_t n);

}  // namespace ffd::io
