// A structural pre-check of a .vdb file before OpenVDB reads it (internal to ffd_io_vdb; no OpenVDB types).
//
// OpenVDB trusts the length fields of its container: a string or metadata value whose 32-bit length has been
// corrupted to ~4e9 makes it allocate and copy gigabytes (a single flipped byte in a 95 kB file ran for
// minutes at 3 GB RSS inside MetaMap::readMeta). This pass walks the container as OpenVDB 10 writes and
// reads it (io::Archive::readHeader, MetaMap::readMeta, GridDescriptor::read; file format versions 221 to
// 224) and checks every length, count and stream offset against the file size before anything is allocated:
//   header:      int64 magic, uint32 file version, uint32 x2 library version, char has-grid-offsets,
//                [char compressed, versions 220-221], 36 bytes UUID
//   file meta:   int32 count; per entry: string name, string type, uint32 size + value bytes
//   grids:       (with grid offsets) int32 count; per grid: string name, string type, string instance
//                parent, int64 grid, block and end positions; the grid's data from the grid position
//                (uint32 compression, its own metadata as above, the transform's map type name, ...), the
//                next descriptor at the end position; a "__delayedload" metadata value (OpenVDB's own table,
//                which it sizes buffers by) is checked against its blosc block headers
//   string:      uint32 length + bytes
// A file with another magic number is left to OpenVDB's own message ("not a VDB file"); a version outside
// 221-224 is refused here (OpenVDB 10 would misparse a damaged version field as an older layout). What it cannot see: damage inside a grid's compressed tree data (see
// docs/reliability.md).
#pragma once

#include <string>

namespace ffd::io::detail {

/// Throws ParseError naming the file, the field and its byte offset when a length, count or offset of the
/// container cannot fit in the file.
void check_vdb_structure(const std::string& path);

}  // namespace ffd::io::detail
