// JSON with positions (ffd/io/json/positioned.hpp).
//
// A SAX pass of nlohmann_json builds the DOM as nlohmann's own DOM parser does, through an iterator that
// publishes how far the parser has read: nlohmann reads its input one character at a time, so when a value or
// key is reported, the last character read is its last character (or the one after it, for a number), or the
// opening bracket of an array or object. The offsets are recorded in the order the parser meets them, which is
// document pre-order; once the DOM is complete (and its addresses stable) an explicit-stack pre-order walk pairs
// them with the values, so no recursion and no per-value path, however deep the document.
#include "ffd/io/json/positioned.hpp"

#include "ffd/io/core/errors.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unordered_set>
#include <vector>

namespace ffd::io {
namespace {

using Value = nlohmann::ordered_json;

/// A path with more components than this keeps kKeptParts at each end ("a.b.(40000 levels).y.z").
constexpr std::size_t kMaxPathParts = 64;
constexpr std::size_t kKeptParts = 16;
/// Objects with more members than this check duplicate keys with a hash set rather than a scan.
constexpr std::size_t kLinearKeyScan = 16;

/// A forward iterator over the text that publishes how far the parser has read: `*latest` is always one past
/// the last character read.
class TrackingIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator(const char* p, const char** latest) : p_(p), latest_(latest) {}
  reference operator*() const { return *p_; }
  TrackingIterator& operator++() {
    *latest_ = ++p_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const TrackingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_;
  const char** latest_;
};

/// The offsets of the values and of the object keys, each in document order.
struct Events {
  std::vector<std::size_t> values;
  std::vector<std::size_t> keys;
};

/// SAX handler that builds the DOM and records positions; on refusal it keeps a message and an offset.
class Builder final : public nlohmann::json_sax<Value> {
 public:
  Builder(Value& root, Events& events, const std::string& text, const char* const* latest, std::size_t max_depth,
          const std::string& too_deep_message)
      : root_(root), events_(events), text_(text), latest_(latest), max_depth_(max_depth), too_deep_(too_deep_message) {}

  bool null() override { return put(Value(nullptr)); }
  bool boolean(bool v) override { return put(Value(v)); }
  bool number_integer(number_integer_t v) override { return put(Value(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(Value(v)); }
  bool number_float(number_float_t v, const string_t&) override { return put(Value(v)); }
  bool string(string_t& v) override { return put(Value(std::move(v))); }
  bool binary(binary_t& v) override { return put(Value::binary(std::move(v))); }

  bool start_object(std::size_t) override { return open(Value::object()); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(Value::array()); }
  bool end_array() override { return close(); }

  bool key(string_t& k) override {
    Open& top = open_.back();
    auto& members = top.value->get_ref<Value::object_t&>();
    if (!top.keys && members.size() >= kLinearKeyScan) {
      top.keys = std::make_unique<std::unordered_set<std::string>>();
      for (const auto& m : members) top.keys->insert(m.first);
    }
    const bool duplicate = top.keys ? !top.keys->insert(k).second
                                    : std::any_of(members.begin(), members.end(), [&](const auto& m) { return m.first == k; });
    if (duplicate) {
      message_ = "duplicate field " + path(&k);
      offset_ = last_read();
      return false;
    }
    events_.keys.push_back(last_read());
    key_ = k;
    return true;
  }

  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& ex) override {
    offset_ = position > 0 ? position - 1 : 0;
    if (ex.id == 406) {
      // out_of_range.406: a number literal too large for a double (nlohmann refuses, rather than store inf).
      const std::string where = path(open_.empty() || open_.back().value->is_array() ? nullptr : &key_);
      message_ = (where.empty() ? "the number" : where) + " is not a finite number (" + token + " overflows a double)";
      return false;
    }
    // "[json.exception.parse_error.101] parse error at line 3, column 4: syntax error ..." -> our own
    // location prefix and nlohmann's explanation.
    std::string what = ex.what();
    const std::size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    message_ = "invalid JSON at column " + std::to_string(line_and_column(text_, offset_).second) + ": " + what;
    return false;
  }

  const std::string& message() const { return message_; }
  std::size_t offset() const { return offset_; }

 private:
  struct Open {
    Value* value;
    std::unique_ptr<std::unordered_set<std::string>> keys;  // an object's keys, once it has many
  };

  std::size_t last_read() const {
    const auto consumed = static_cast<std::size_t>(*latest_ - text_.data());
    return consumed > 0 ? consumed - 1 : 0;
  }

  /// The path of the value the parser is at ("stages[1].degree"; "" for the root): each open container's last
  /// member is the next one's, and in the innermost the next place is array index size() or member `key`
  /// (nullptr for an array). Built only for a message.
  std::string path(const std::string* key) const {
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < open_.size(); ++i) {
      const Value& c = *open_[i].value;
      const bool innermost = i + 1 == open_.size();
      if (c.is_array()) {
        parts.push_back("[" + std::to_string(innermost ? c.size() : c.size() - 1) + "]");
      } else {
        parts.push_back(innermost ? *key : c.get_ref<const Value::object_t&>().back().first);
      }
    }
    std::string out;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (parts.size() > kMaxPathParts && k == kKeptParts) {
        out += ".(" + std::to_string(parts.size() - 2 * kKeptParts) + " levels)";
        k = parts.size() - kKeptParts;
      }
      const std::string& p = parts[k];
      out += (out.empty() || p[0] == '[') ? p : "." + p;
    }
    return out;
  }

  /// Inserts v where the parser is (root, array element or object member) and returns it.
  Value* place(Value&& v) {
    events_.values.push_back(last_read());
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Value& top = *open_.back().value;
    if (top.is_array()) {
      auto& elements = top.get_ref<Value::array_t&>();
      elements.push_back(std::move(v));
      return &elements.back();
    }
    // The key is known to be new (key() refused duplicates): append without ordered_map's linear lookup.
    auto& members = top.get_ref<Value::object_t&>();
    static_cast<Value::object_t::Container&>(members).emplace_back(key_, std::move(v));
    return &members.back().second;
  }

  bool put(Value&& v) {
    place(std::move(v));
    return true;
  }
  bool open(Value&& v) {
    if (open_.size() >= max_depth_) {
      message_ = too_deep_;
      offset_ = last_read();
      return false;
    }
    Value* p = place(std::move(v));
    open_.push_back({p, nullptr});
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }

  Value& root_;
  Events& events_;
  const std::string& text_;
  const char* const* latest_;
  std::size_t max_depth_;
  const std::string& too_deep_;
  std::vector<Open> open_;
  std::string key_;
  std::string message_;
  std::size_t offset_ = 0;
};

}  // namespace

std::pair<long, long> line_and_column(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  long line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, static_cast<long>(offset - line_start) + 1};
}

PositionedJson::PositionedJson(const std::string& text, const std::string& source, std::size_t max_depth,
                               const std::string& too_deep_message)
    : text_(&text), root_(std::make_unique<Value>()) {
  Events events;
  const char* begin = text.data();
  const char* latest = begin;
  Builder builder(*root_, events, text, &latest, max_depth, too_deep_message);
  const bool ok = Value::sax_parse(TrackingIterator(begin, &latest), TrackingIterator(begin + text.size(), &latest),
                                   &builder, Value::input_format_t::json, /*strict=*/true);
  if (!ok) {
    throw ParseError(source, builder.message().empty() ? "invalid JSON" : builder.message(),
                     line_and_column(text, builder.offset()).first);
  }

  // Pre-order walk of the finished DOM (ordered_json keeps document order), pairing values with offsets.
  positions_.reserve(events.values.size());
  std::vector<std::pair<const Value*, bool>> work{{root_.get(), false}};
  std::size_t next_value = 0;
  std::size_t next_key = 0;
  while (!work.empty() && next_value < events.values.size()) {
    const auto [v, member] = work.back();
    work.pop_back();
    Position p{events.values[next_value++], 0, false};
    if (member && next_key < events.keys.size()) {
      p.key = events.keys[next_key++];
      p.has_key = true;
    }
    positions_.emplace(v, p);
    if (v->is_array()) {
      const auto& elements = v->get_ref<const Value::array_t&>();
      for (auto it = elements.rbegin(); it != elements.rend(); ++it) work.push_back({&*it, false});
    } else if (v->is_object()) {
      const auto& members = v->get_ref<const Value::object_t&>();
      for (auto it = members.rbegin(); it != members.rend(); ++it) work.push_back({&it->second, true});
    }
  }
}

long PositionedJson::line(const Value& value) const {
  const auto it = positions_.find(&value);
  return it == positions_.end() ? 0 : line_and_column(*text_, it->second.value).first;
}

std::string PositionedJson::column_note(const Value& value, bool key) const {
  const auto it = positions_.find(&value);
  if (it == positions_.end()) return {};
  const std::size_t end = text_->find_last_not_of(" \t\r\n");
  if (text_->find('\n') < end) return {};  // several lines: the line number says where
  const std::size_t at = key && it->second.has_key ? it->second.key : it->second.value;
  return " (column " + std::to_string(line_and_column(*text_, at).second) + ")";
}

long PositionedJson::key_line(const Value& member_value) const {
  const auto it = positions_.find(&member_value);
  if (it == positions_.end()) return 0;
  return line_and_column(*text_, it->second.has_key ? it->second.key : it->second.value).first;
}

std::string read_text_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path, path + ": cannot read: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, path + ": cannot read: " + std::strerror(errno));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path, path + ": cannot read: read error");
  return text;
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
std::string child_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string type_name(const PositionedJson::Value& v) {
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  if (v.is_boolean()) return "a boolean";
  return "null";
}

}  // namespace ffd::io
