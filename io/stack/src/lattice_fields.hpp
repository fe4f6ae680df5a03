// The fields the lattice stages of a stack file share (docs/stack-format.md "bernstein", "blend",
// "shape_by_example"): the frame (`origin`, `axes`), the `degree`, and control nets given as `control_points` or
// `displacements`, read with messages naming the field and its line, and written alike. A codec's own fields are its
// own (src/<type>_codec.cpp).
#pragma once

#include "codec.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stages/blend/blend.hpp"

#include <string>
#include <vector>

namespace ffd::io::detail {

/// `origin` and `axes` of the object at `path`; a degenerate frame is refused with the two quantities kernel::Frame
/// compares. `box` names the box in the missing-field hints ("box": "the box corner X0").
kernel::Frame read_frame(const json& stage, const std::string& path, const StackFields& fields,
                         const std::string& box = "box");

/// `degree`: 3 integers in 1..`max`; `why_max` (" (...)") is appended to the range message when given.
kernel::Degree read_degree(const json& stage, const std::string& path, const StackFields& fields,
                           int max = kernel::kMaxDegree, const std::string& why_max = "");

/// An array of (l+1)(m+1)(n+1) [x, y, z] triples at `path`, in the lattice index order.
std::vector<kernel::Vec3> read_net(const json& v, const std::string& path, const kernel::Degree& degree,
                                   const StackFields& fields);

/// Exactly one of `control_points` or `displacements` of the object at `path`, as absolute control points (a
/// displacement is added to the rest position of its point). `what` names the net in the refusal when both or
/// neither are given (" (the base lattice)", or empty). Sets `*net_json` to the array read, for later messages.
std::vector<kernel::Vec3> read_control_net(const json& object, const std::string& path, const kernel::Frame& frame,
                                           const kernel::Degree& degree, const StackFields& fields,
                                           const std::string& what, const json** net_json = nullptr);

/// An array of `count` finite numbers at `path`; `per` says what each is for in the count message ("shape").
std::vector<double> read_numbers(const json& v, const std::string& path, std::size_t count, const char* per,
                                 const StackFields& fields);

/// An array of `count` intervals [lo, hi] (lo <= hi, finite) at `path`; `per` says what each is for in the count
/// message ("shape", "parameter").
std::vector<kernel::WeightInterval> read_intervals(const json& v, const std::string& path, std::size_t count,
                                                   const char* per, const StackFields& fields);
/// "[[lo, hi], ...]".
void append_intervals(std::string& out, const std::vector<kernel::WeightInterval>& box);
/// "[a, b, ...]".
void append_numbers(std::string& out, const std::vector<double>& values);

/// The frame and degree lines of a written stage: "      \"origin\": ...,\n      \"axes\": [...],\n
/// \"degree\": [...],\n".
void append_frame_and_degree(std::string& out, const kernel::Frame& frame, const kernel::Degree& degree);

/// A net as a JSON array with one triple per line, each line starting with `indent`; the closing bracket is indented
/// two spaces less.
void append_net(std::string& out, const std::vector<kernel::Vec3>& net, const char* indent);

}  // namespace ffd::io::detail
