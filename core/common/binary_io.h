#pragma once
// Reading and writing raw little-endian arrays, with errors that name the file.
#include <cstdint>
#include <string>
#include <vector>

namespace headcast {

// Reads a whole file; throws Error naming the path if it cannot.
std::vector<uint8_t> read_file_bytes(const std::string& path);
// A small text file (a PEM certificate, a key): "cannot read 'PATH'" if it cannot.
std::string read_text_file(const std::string& path);

// Reads a raw array of T; throws Error if the size is not a multiple of sizeof(T) or,
// when expected_count >= 0, not exactly expected_count elements.
template <typename T>
std::vector<T> read_raw_array(const std::string& path, long expected_count = -1);

// Writes data to path atomically: to "path.tmp.<pid>" first, then rename(), so a reader
// never sees a half-written file and a failed write (full disk) leaves the old one.
void write_file_atomic(const std::string& path, const void* data, size_t size);

}  // namespace headcast
