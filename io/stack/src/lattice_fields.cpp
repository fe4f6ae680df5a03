// The lattice stages' shared fields (lattice_fields.hpp).
#include "lattice_fields.hpp"

#include <cmath>
#include <sstream>

namespace ffd::io::detail {
namespace {

using kernel::Degree;
using kernel::Mat3;
using kernel::Vec3;

std::string degree_string(const Degree& d) {
  return "[" + std::to_string(d[0]) + "," + std::to_string(d[1]) + "," + std::to_string(d[2]) + "]";
}

int degree_entry(const json& v, const std::string& path, const StackFields& fields, int max, const std::string& why) {
  if (!v.is_number_integer()) fields.fail(v, path + " must be an integer, not " + type_name(v));
  const long long d = v.get<long long>();
  if (d < 1 || d > max) fields.fail(v, path + " is " + std::to_string(d) + ", must be between 1 and " + std::to_string(max) + why);
  return static_cast<int>(d);
}

}  // namespace

kernel::Frame read_frame(const json& stage, const std::string& path, const StackFields& fields, const std::string& box) {
  const std::string the = box == "box" ? "the " : "the " + box + "'s ";
  const Vec3 origin =
      fields.vec3(fields.require(stage, path, "origin", " (" + the + (box == "box" ? "box " : "") + "corner X0)"),
                  child_path(path, "origin"));
  const std::string axes_path = child_path(path, "axes");
  const json& axes_json = fields.require(stage, path, "axes", " (" + the + "edge vectors [S, T, U])");
  if (!axes_json.is_array()) {
    fields.fail(axes_json, axes_path + " must be an array of 3 edge vectors [S, T, U], not " + type_name(axes_json));
  }
  if (axes_json.size() != 3) {
    fields.fail(axes_json, axes_path + " has " + std::to_string(axes_json.size()) + " entries, expected 3 ([S, T, U])");
  }
  Mat3 axes;
  for (int c = 0; c < 3; ++c) axes.col(c) = fields.vec3(axes_json[c], child_path(axes_path, c));
  try {
    return kernel::Frame(origin, axes);
  } catch (const kernel::InvalidArgument&) {
    // The decision is kernel::Frame's; the message gives the two quantities it compares.
    const double volume = std::abs(axes.determinant());
    const double scale = axes.col(0).norm() * axes.col(1).norm() * axes.col(2).norm();
    std::ostringstream msg;
    msg.precision(3);
    msg << path << " has a degenerate frame: |det [S T U]| = " << volume << " is tiny relative to |S||T||U| = " << scale
        << " (the axes must span a parallelepiped of non-zero volume)";
    fields.fail(axes_json, msg.str());
  }
}

Degree read_degree(const json& stage, const std::string& path, const StackFields& fields, int max,
                   const std::string& why_max) {
  const std::string degree_path = child_path(path, "degree");
  const json& degree_json = fields.require(stage, path, "degree", " ([l, m, n])");
  if (!degree_json.is_array()) {
    fields.fail(degree_json, degree_path + " must be an array of 3 integers [l, m, n], not " + type_name(degree_json));
  }
  if (degree_json.size() != 3) {
    fields.fail(degree_json,
                degree_path + " has " + std::to_string(degree_json.size()) + " entries, expected 3 ([l, m, n])");
  }
  Degree degree{};
  for (int c = 0; c < 3; ++c) degree[c] = degree_entry(degree_json[c], child_path(degree_path, c), fields, max, why_max);
  return degree;
}

std::vector<Vec3> read_net(const json& v, const std::string& path, const Degree& degree, const StackFields& fields) {
  const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  if (!v.is_array()) fields.fail(v, path + " must be an array of [x, y, z] triples, not " + type_name(v));
  if (v.size() != expected) {
    fields.fail(v, path + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(expected) +
                       " for degree " + degree_string(degree));
  }
  std::vector<Vec3> net(expected);
  for (std::size_t p = 0; p < expected; ++p) net[p] = fields.vec3(v[p], child_path(path, p));
  return net;
}

std::vector<Vec3> read_control_net(const json& object, const std::string& path, const kernel::Frame& frame,
                                   const Degree& degree, const StackFields& fields, const std::string& what,
                                   const json** net_json) {
  const bool has_points = object.contains("control_points");
  if (has_points == object.contains("displacements")) {
    fields.fail(object, path + (has_points ? " has both control_points and displacements"
                                           : " has neither control_points nor displacements") +
                            "; give exactly one" + what);
  }
  const char* key = has_points ? "control_points" : "displacements";
  const json& v = object.at(key);
  if (net_json != nullptr) *net_json = &v;
  std::vector<Vec3> net = read_net(v, child_path(path, key), degree, fields);
  if (!has_points) {
    const kernel::BernsteinLattice rest(frame, degree);
    for (std::size_t p = 0; p < net.size(); ++p) net[p] += rest.control_points()[p];
  }
  return net;
}

std::vector<double> read_numbers(const json& v, const std::string& path, std::size_t count, const char* per,
                                 const StackFields& fields) {
  if (!v.is_array()) fields.fail(v, path + " must be an array of numbers, not " + type_name(v));
  if (v.size() != count) {
    fields.fail(v, path + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(count) +
                       " (one per " + per + ")");
  }
  std::vector<double> out(count);
  for (std::size_t k = 0; k < count; ++k) out[k] = fields.number(v[k], child_path(path, k));
  return out;
}

std::vector<kernel::WeightInterval> read_intervals(const json& v, const std::string& path, std::size_t count,
                                                   const char* per, const StackFields& fields) {
  if (!v.is_array()) fields.fail(v, path + " must be an array of [lo, hi] intervals, not " + type_name(v));
  if (v.size() != count) {
    fields.fail(v, path + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(count) +
                       " (one [lo, hi] per " + per + ")");
  }
  std::vector<kernel::WeightInterval> box(count);
  for (std::size_t k = 0; k < count; ++k) {
    const json& iv = v[k];
    const std::string iv_path = child_path(path, k);
    if (!iv.is_array() || iv.size() != 2) {
      fields.fail(iv, iv_path + " must be an interval [lo, hi] of 2 numbers, not " +
                          (iv.is_array() ? "an array of " + std::to_string(iv.size()) : type_name(iv)));
    }
    const double lo = fields.number(iv[0], child_path(iv_path, 0));
    const double hi = fields.number(iv[1], child_path(iv_path, 1));
    if (lo > hi) {
      std::ostringstream msg;
      msg << iv_path << " has lo " << lo << " > hi " << hi << " (an interval [lo, hi] needs lo <= hi)";
      fields.fail(iv, msg.str());
    }
    box[k] = {lo, hi};
  }
  return box;
}

void append_intervals(std::string& out, const std::vector<kernel::WeightInterval>& box) {
  out += "[";
  for (std::size_t k = 0; k < box.size(); ++k) {
    if (k > 0) out += ", ";
    out += "[";
    append_number(out, box[k].lo);
    out += ", ";
    append_number(out, box[k].hi);
    out += "]";
  }
  out += "]";
}

void append_numbers(std::string& out, const std::vector<double>& values) {
  out += "[";
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) out += ", ";
    append_number(out, values[k]);
  }
  out += "]";
}

void append_frame_and_degree(std::string& out, const kernel::Frame& frame, const Degree& d) {
  out += "      \"origin\": ";
  append_vec3(out, frame.origin());
  out += ",\n      \"axes\": [";
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ", ";
    append_vec3(out, frame.axes().col(c));
  }
  out += "],\n      \"degree\": [" + std::to_string(d[0]) + ", " + std::to_string(d[1]) + ", " + std::to_string(d[2]) + "],\n";
}

void append_net(std::string& out, const std::vector<Vec3>& net, const char* indent) {
  out += "[";
  for (std::size_t p = 0; p < net.size(); ++p) {
    out += p == 0 ? "\n" : ",\n";
    out += indent;
    append_vec3(out, net[p]);
  }
  out += "\n";
  out += std::string(std::string(indent).size() - 2, ' ') + "]";
}

}  // namespace ffd::io::detail
