// Reading untrusted input files and writing outputs, for every reader and writer of the project.
//
// Inputs are read only from regular files: the file is opened non-blocking and checked with
// fstat before a byte is read, so a FIFO (which would block until a writer comes), a device
// (/dev/zero never ends), a directory or a socket is refused by name instead of hanging or
// allocating without bound.
//
// Outputs are checked before the work that produces them (check_output_file: the folder exists
// and can be written, the path is not a folder or a device) and written atomically: into a
// temporary file beside the target, then renamed over it, so a failed or interrupted write never
// leaves a partial file under the final name. (Atomic against failures, not a durability barrier:
// no fsync.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "host/io/file_error.h"

namespace pvn3d {

// Larger input files are refused before anything is allocated (a full-size model is ~160 MB).
constexpr uint64_t kMaxInputFileBytes = uint64_t{2} << 30;

namespace detail {
// Opens, checks and reads `path`; `buffer(n)` returns where to put its n bytes.
void read_regular_file(const std::string& path, uint64_t max_bytes,
                       const std::function<char*(size_t)>& buffer);
}  // namespace detail

// The whole file. Throws FileError "PATH: cannot open the file: No such file or directory",
// "PATH: is a FIFO (named pipe), not a regular file", "PATH: is a directory, not a file", ...
template <typename Byte = uint8_t>
std::vector<Byte> read_regular_file(const std::string& path,
                                    uint64_t max_bytes = kMaxInputFileBytes) {
  static_assert(sizeof(Byte) == 1);
  std::vector<Byte> bytes;
  detail::read_regular_file(path, max_bytes, [&](size_t n) {
    bytes.resize(n);
    return reinterpret_cast<char*>(bytes.data());
  });
  return bytes;
}

// The same checks without reading, for readers that open the file themselves.
void require_regular_file(const std::string& path);
// An existing directory (a dataset, a folder of models); `what` names it in the message.
void require_directory(const std::string& path, const std::string& what);

// Before the work: `path` can be written as a file. Throws FileError naming the path and
// `option` ("--out") when its folder does not exist or cannot be written, or when the path is a
// directory or anything but a regular file.
void check_output_file(const std::string& path, const std::string& option);
// Whether two paths name the same file (existing or not): compared after resolving symbolic
// links, "." and "..".
bool same_file_path(const std::string& a, const std::string& b);

// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename). Throws
// FileError naming the path; the temporary file is removed on failure.
void write_file_atomically(const std::string& path, std::span<const uint8_t> bytes);
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace pvn3d
