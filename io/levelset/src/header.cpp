// Structural pre-check of .vdb files (see vdb_header.hpp).
#include "header.hpp"

#include "ffd/io/core/errors.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>

namespace ffd::io::detail {
namespace {

constexpr std::int64_t kVdbMagic = 0x56444220;        // OPENVDB_MAGIC
constexpr std::uint32_t kOldestVersion = 221;          // OPENVDB_FILE_VERSION_FLOAT_FRUSTUM_BBOX
constexpr std::uint32_t kNewestVersion = 224;          // OPENVDB_FILE_VERSION_MULTIPASS_IO (OpenVDB 10 writes it)
constexpr std::uint32_t kNodeMaskCompression = 222;    // per-grid compression flags from here on
constexpr std::size_t kUuidBytes = 36;
constexpr std::uint64_t kMaxNameBytes = 4096;            // metadata names and type names, map type names

/// Reads little-endian fields of known size with the offset of each, refusing reads past the end.
class Walker {
 public:
  Walker(std::ifstream& in, const std::string& path, std::uint64_t size) : in_(in), path_(path), size_(size) {}

  std::uint64_t offset() const { return at_; }
  std::uint64_t left() const { return size_ - at_; }

  template <class T>
  T read(const char* what) {
    T v{};
    need(sizeof(T), what);
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) fail(std::string("cannot read ") + what);
    at_ += sizeof(T);
    return v;
  }
  void skip(std::uint64_t n, const std::string& what) {
    need(n, what);
    at_ += n;
    in_.seekg(static_cast<std::streamoff>(at_));
  }
  void seek(std::uint64_t to, const std::string& what) {
    if (to > size_) fail(what + " points to byte " + std::to_string(to) + ", past the end of the file");
    at_ = to;
    in_.seekg(static_cast<std::streamoff>(at_));
  }
  /// A length-prefixed string (uint32 length, then the bytes), skipped; returns its text when it is at most
  /// `keep` bytes long. `limit` bounds the length beyond the file size (names: kMaxNameBytes).
  std::string string(const std::string& what, std::uint64_t limit = UINT64_MAX, std::size_t keep = 0) {
    const std::uint64_t start = at_;
    const std::uint32_t n = read<std::uint32_t>(what.c_str());
    if (n > left())
      fail(what + " at byte " + std::to_string(start) + " declares " + std::to_string(n) + " bytes, but only " +
           std::to_string(left()) + " follow");
    if (n > limit)
      fail(what + " at byte " + std::to_string(start) + " declares " + std::to_string(n) +
           " bytes, longer than any name OpenVDB writes (" + std::to_string(limit) + ")");
    std::string text;
    if (n <= keep) {
      text.resize(n);
      in_.read(text.data(), n);
    }
    skip(n, what);
    return text;
  }
  /// A MetaMap: int32 count; per entry a name, a type name and a uint32-sized value.
  void metadata(const std::string& where) {
    const std::uint64_t start = at_;
    const std::int32_t count = read<std::int32_t>("the metadata count");
    constexpr std::uint64_t kMinEntryBytes = 12;  // three empty length fields
    if (count < 0 || static_cast<std::uint64_t>(count) * kMinEntryBytes > left())
      fail(where + " metadata at byte " + std::to_string(start) + " declares " + std::to_string(count) +
           " entries, which cannot fit in the " + std::to_string(left()) + " bytes that follow");
    for (std::int32_t i = 0; i < count; ++i) {
      const std::string entry = where + " metadata entry " + std::to_string(i);
      string(entry + " name", kMaxNameBytes);
      const std::string type = string(entry + " type", kMaxNameBytes, kMaxNameBytes);
      const std::uint64_t value_at = at_;
      const std::uint32_t n = read<std::uint32_t>((entry + " value").c_str());
      if (n > left())
        fail(entry + " value at byte " + std::to_string(value_at) + " declares " + std::to_string(n) +
             " bytes, but only " + std::to_string(left()) + " follow");
      if (type == "__delayedload") delayed_load(entry, n);
      seek(value_at + 4 + n, entry + " value");
    }
  }
  /// io::DelayedLoadMetadata's value (OpenVDB parses it itself, sizing buffers by its counts): uint32 count;
  /// a mask block (uint32 bytes: blosc data of count int8, or 0 and count raw bytes); a compressed-size block
  /// (uint32 bytes: 0xffffffff for none, blosc data of count int64, or 0 and count*8 raw bytes). OpenVDB
  /// sizes its buffers by the count and by the blosc headers: a damaged byte here gave std::bad_alloc.
  void delayed_load(const std::string& entry, std::uint32_t n) {
    if (n == 0) return;
    const std::uint64_t end = at_ + n;
    auto bad = [&](const std::string& why) { fail(entry + " (delayed-load table) at byte " + std::to_string(at_) + ": " + why); };
    if (n < 8) bad("shorter than its header");
    const std::uint32_t count = read<std::uint32_t>("the delayed-load count");
    // One entry per leaf node, and every leaf takes bytes of the file.
    if (count > size_) bad(std::to_string(count) + " entries, more than the file has bytes");
    for (const std::uint64_t element : {std::uint64_t{1}, std::uint64_t{8}}) {
      if (element == 8 && at_ == end) return;
      if (end - at_ < 4) bad("ends inside a block size");
      const std::uint32_t bytes = read<std::uint32_t>("a delayed-load block size");
      if (element == 8 && bytes == 0xffffffffu) return;
      const std::uint64_t expected = static_cast<std::uint64_t>(count) * element;
      if (bytes == 0) {
        if (expected > end - at_) bad(std::to_string(count) + " entries do not fit in the value");
        skip(expected, "a delayed-load block");
        continue;
      }
      constexpr std::uint32_t kBloscHeaderBytes = 16;
      if (bytes > end - at_ || bytes < kBloscHeaderBytes) bad("a compressed block of " + std::to_string(bytes) + " bytes does not fit");
      std::uint32_t header[4];
      in_.read(reinterpret_cast<char*>(header), sizeof(header));
      if (!in_) bad("cannot read a compressed block header");
      // blosc header: version bytes, then uncompressed size, block size and compressed size (little endian).
      // OpenVDB pads short buffers before compressing them (a 64-byte table is stored as 128 bytes), so the
      // uncompressed size may exceed the table's by that much.
      constexpr std::uint64_t kBloscPadBytes = 128;
      if (header[3] != bytes || header[1] < expected || header[1] > expected + kBloscPadBytes)
        bad("a compressed block holds " + std::to_string(header[1]) + " bytes in " + std::to_string(header[3]) +
            " where the table needs " + std::to_string(expected) + " in " + std::to_string(bytes));
      seek(at_ + bytes, "a delayed-load block");  // at_ is still the block's start
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(path_, "corrupt VDB file: " + what + " (the file has " + std::to_string(size_) +
                                " bytes: truncated or damaged)");
  }

 private:
  void need(std::uint64_t n, const std::string& what) const {
    if (n > left())
      fail("file ends at byte " + std::to_string(size_) + " inside " + what + " (at byte " + std::to_string(at_) + ")");
  }

  std::ifstream& in_;
  const std::string& path_;
  std::uint64_t size_;
  std::uint64_t at_ = 0;
};

}  // namespace

void check_vdb_structure(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return;  // the reader reports it
  const auto end = in.tellg();
  if (end < 0) return;
  const std::uint64_t size = static_cast<std::uint64_t>(end);
  in.seekg(0);
  constexpr std::uint64_t kHeaderBytes = 8 + 4 + 4 + 4 + 1 + kUuidBytes;
  if (size < kHeaderBytes) return;  // OpenVDB says "not a VDB file" / truncated in its own words

  Walker w(in, path, size);
  if (w.read<std::int64_t>("the magic number") != kVdbMagic) return;
  const std::uint32_t version = w.read<std::uint32_t>("the file version");
  // OpenVDB 10 itself would parse an older layout (no library version, no offsets flag) and, on a damaged
  // version field, misread the rest: a zeroed byte here made it run for minutes.
  if (version < kOldestVersion)
    w.fail("file format version " + std::to_string(version) + " at byte 8 is older than the oldest supported (" +
           std::to_string(kOldestVersion) + "; re-save the file with a current OpenVDB)");
  if (version > kNewestVersion)
    w.fail("file format version " + std::to_string(version) + " at byte 8 is newer than this build reads (" +
           std::to_string(kNewestVersion) + ", OpenVDB 10)");
  (void)w.read<std::uint32_t>("the library major version");
  (void)w.read<std::uint32_t>("the library minor version");
  const bool offsets = w.read<char>("the grid-offsets flag") != 0;
  if (version < kNodeMaskCompression) (void)w.read<char>("the compression flag");
  w.skip(kUuidBytes, "the UUID");
  w.metadata("file");
  if (!offsets) return;  // grids follow one after another; nothing more to check without reading them

  const std::uint64_t count_at = w.offset();
  const std::int32_t grids = w.read<std::int32_t>("the grid count");
  constexpr std::uint64_t kMinDescriptorBytes = 3 * 4 + 3 * 8;
  if (grids < 0 || static_cast<std::uint64_t>(grids) * kMinDescriptorBytes > w.left())
    w.fail("the grid count at byte " + std::to_string(count_at) + " is " + std::to_string(grids) +
           ", more descriptors than the " + std::to_string(w.left()) + " bytes that follow can hold");
  for (std::int32_t g = 0; g < grids; ++g) {
    const std::string grid = "grid " + std::to_string(g);
    const std::uint64_t descriptor_at = w.offset();
    w.string(grid + " name");
    w.string(grid + " type");
    w.string(grid + " instance parent");
    const auto grid_pos = w.read<std::int64_t>("the grid position");
    const auto block_pos = w.read<std::int64_t>("the block position");
    const auto end_pos = w.read<std::int64_t>("the end position");
    const std::uint64_t after = w.offset();
    if (grid_pos < static_cast<std::int64_t>(after) || block_pos < grid_pos || end_pos < block_pos ||
        static_cast<std::uint64_t>(end_pos) > size)
      w.fail(grid + " (descriptor at byte " + std::to_string(descriptor_at) + ") has stream positions " +
             std::to_string(grid_pos) + ", " + std::to_string(block_pos) + ", " + std::to_string(end_pos) +
             " that are out of order or past the end");
    w.seek(static_cast<std::uint64_t>(grid_pos), grid + " position");
    if (version >= kNodeMaskCompression) (void)w.read<std::uint32_t>("the grid compression flags");
    w.metadata(grid);
    // The transform follows: its map's type name (a stream misaligned by a damaged metadata length reads
    // arbitrary bytes here as a length).
    w.string(grid + " transform type", kMaxNameBytes);
    w.seek(static_cast<std::uint64_t>(end_pos), grid + " end position");
  }
}

}  // namespace ffd::io::detail
