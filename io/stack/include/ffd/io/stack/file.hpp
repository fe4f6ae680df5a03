// Deformation stack files: the JSON format of docs/stack-format.md, version 1 (nlohmann_json).
//
// The reader refuses anything the format page does not allow and says what and where, naming the field and
// index ("stages[1].displacements has 63 entries, expected 64 for degree [3,3,3]") and the line it is on:
// unknown `format` or `version`, unknown or duplicate fields, wrong array lengths, numbers a double cannot
// hold, a degenerate frame, a degree outside 1..kernel::kMaxDegree, both or neither of `control_points` /
// `displacements`, a procedural stage's malformed field (a toward parallel to its axis, an empty range, a scale or
// factor <= 0, an unknown profile), a stage type it does not know, and JSON syntax errors (with line and column).
// The writer emits `control_points` with shortest round-trip decimal numbers: write then read gives back the
// same doubles bit for bit.
#pragma once

#include "ffd/kernel/stack.hpp"

#include <string>

namespace ffd::io {

/// The `format` string of a stack file.
inline constexpr const char* kStackFormatName = "ffd-stack";
/// The only `version` this reader and writer know.
inline constexpr int kStackFormatVersion = 1;
/// The deepest JSON nesting a stack file may have: the format needs four levels (file, stages, stage, a
/// control point); the margin leaves room for later stage types. Deeper input is refused while parsing, before
/// the document is built (ffd/io/json/positioned.hpp).
inline constexpr int kStackMaxNesting = 16;
/// The most stages a stack file may hold. Every map, Jacobian and inverse evaluates all stages in turn and the
/// certificate checks each one, so a longer stack is a runaway file rather than a model.
inline constexpr std::size_t kStackMaxStages = 256;

/// Reads a stack file. Throws IoError when the file cannot be read, ParseError (path, line, a message naming
/// the field and index) when its content is malformed or not a valid stack.
kernel::DeformationStack read_stack(const std::string& path);

/// Parses stack JSON text; `source_name` stands for the file in messages (a path, or "<stdin>").
/// Throws ParseError as read_stack does.
kernel::DeformationStack parse_stack(const std::string& text, const std::string& source_name);

/// The stack as JSON text (docs/stack-format.md, `control_points`, full round-trip precision, one control point
/// per line). Throws kernel::InvalidArgument for a stage type the writer does not know.
std::string stack_to_json(const kernel::DeformationStack& stack);

/// Writes the stack file atomically (temporary file, then rename): on any failure the target is left as it
/// was. Throws IoError naming the path, or kernel::InvalidArgument as stack_to_json (before touching the disk).
void write_stack(const kernel::DeformationStack& stack, const std::string& path);

}  // namespace ffd::io
