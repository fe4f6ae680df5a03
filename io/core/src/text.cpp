// The round-trip decimal form (ffd/io/core/text.hpp): std::to_chars without a format or precision gives the
// shortest representation that std::from_chars reads back as the same value (C++17 [charconv]).
#include "ffd/io/core/text.hpp"

#include <algorithm>
#include <cctype>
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

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string w = lower(word);
  // Levenshtein distance, two rows.
  auto distance = [&](const std::string& c) {
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= w.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (w[i - 1] == c[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    return prev[c.size()];
  };
  std::size_t best = std::string::npos;
  std::string pick;
  for (const std::string& c : candidates) {
    const std::size_t d = distance(lower(c));
    if (d < best) best = d, pick = c;
  }
  if (pick.empty() || best == 0 || best > 2 || 2 * best >= w.size()) return {};
  return "; did you mean \"" + pick + "\"?";
}

}  // namespace ffd::io
