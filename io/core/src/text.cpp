// The round-trip decimal form (ffd/io/core/text.hpp): std::to_chars without a format or precision gives the
// shortest representation that std::from_chars reads back as the same value (C++17 [charconv]).
#include "ffd/io/core/text.hpp"

#include <charconv>

namespace ffd::io {

void append_round_trip(std::string& out, double v) {
  char buf[32];  // the longest shortest-form double ("-2.2250738585072014e-308") has 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string round_trip(double v) {
  std::string s;
  append_round_trip(s, v);
  return s;
}

}  // namespace ffd::io
