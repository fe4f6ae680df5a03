// Atomic writes (docs/design.md §6): write to a temporary file beside the target, then rename over it, so a
// failed run leaves no half-written output. The input is never modified.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace ffd::io {

/// Calls write(stream) on a temporary file in the target's directory, flushes, fsyncs and renames it to
/// `path`. If write throws or the stream fails, the temporary file is removed and the target left as it was;
/// throws IoError naming the path. `binary` opens the stream in binary mode.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           bool binary = true);

/// Variant for writers that need a file name (e.g. OpenVDB, CGAL writers): write(tmp_path) must create
/// tmp_path; it is then renamed to `path`. On any exception the temporary is removed.
void write_path_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

}  // namespace ffd::io
