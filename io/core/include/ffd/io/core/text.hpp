// Numbers in text files: the one round-trip decimal form every io writer of plain-text numbers uses (points
// files, ASCII meshes). The JSON writers keep nlohmann's dump, which is round-trip too (docs/stack-format.md).
#pragma once

#include <string>
#include <vector>

namespace ffd::io {

/// Appends the shortest decimal form of v that reads back as exactly v (strtod, std::from_chars, iostream >>):
/// std::to_chars' shortest form, fixed or scientific whichever is shorter ("0.1", "2", "1e+16", "1e-05", "-0",
/// "5e-324"), "inf", "-inf" and "nan" for the non-finite. Pure and allocation-free apart from `out`: safe to
/// call from any thread, TBB workers included.
void append_round_trip(std::string& out, double v);

/// The same form as a string.
std::string round_trip(double v);

/// For a message about an unknown name: `; did you mean "X"?` for the candidate closest to `word` by edit distance
/// (case-insensitive), when it is close (at most 2 edits, and fewer than half the word's letters); else empty.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace ffd::io
