#pragma once
// Bounds-checked little-endian serialisation for the database cache. Every read past
// the end throws an Error that names the file as corrupt.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace headcast {

class ByteWriter {
 public:
  template <typename T>
  void put(const T& v) { raw(&v, sizeof(T)); }
  // Arrays start 8-byte aligned (relative to the stream's start), so that a reader over a
  // memory map can use them in place.
  template <typename T>
  void put_array(const T* p, size_t n) {
    put<uint64_t>(n);
    bytes_.resize((bytes_.size() + 7) & ~size_t(7), 0);
    raw(p, n * sizeof(T));
  }
  void put_string(const std::string& s) { put_array(s.data(), s.size()); }
  void raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string name)
      : begin_(data), p_(data), end_(data + size), name_(std::move(name)) {}
  template <typename T>
  T get() { T v; raw(&v, sizeof(T)); return v; }
  template <typename T>
  std::vector<T> get_array(size_t max_count) {
    const uint64_t n = get<uint64_t>();
    align();
    if (n > max_count || n * sizeof(T) > static_cast<size_t>(end_ - p_)) corrupt();
    std::vector<T> v(n);
    raw(v.data(), n * sizeof(T));
    return v;
  }
  template <typename T>
  void get_into(T* out, size_t expected_count) {
    if (get<uint64_t>() != expected_count) corrupt();
    align();
    raw(out, expected_count * sizeof(T));
  }
  // The array in place (no copy): valid while the underlying bytes are.
  template <typename T>
  const T* view_array(size_t expected_count) {
    if (get<uint64_t>() != expected_count) corrupt();
    align();
    if (expected_count * sizeof(T) > static_cast<size_t>(end_ - p_)) corrupt();
    const T* out = reinterpret_cast<const T*>(p_);
    p_ += expected_count * sizeof(T);
    return out;
  }
  std::string get_string() {
    auto v = get_array<char>(1 << 20);
    return std::string(v.begin(), v.end());
  }
  void raw(void* out, size_t n) {
    if (n > static_cast<size_t>(end_ - p_)) corrupt();
    if (n > 0) std::memcpy(out, p_, n);
    p_ += n;
  }
  bool at_end() const { return p_ == end_; }
  void align() {
    const size_t pos = static_cast<size_t>(p_ - begin_);
    const size_t pad = ((pos + 7) & ~size_t(7)) - pos;
    if (pad > static_cast<size_t>(end_ - p_)) corrupt();
    p_ += pad;
  }
  [[noreturn]] void corrupt() const {
    throw Error("database cache '" + name_ + "' is corrupt (truncated or inconsistent); rebuild it with `headcast db build`");
  }

 private:
  const uint8_t* begin_;
  const uint8_t* p_;
  const uint8_t* end_;
  std::string name_;
};

// 64-bit hash of a byte range (word-wise FNV-style mixing): detects corruption, fast.
uint64_t hash_bytes(const uint8_t* data, size_t size);

}  // namespace headcast
