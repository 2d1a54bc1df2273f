#pragma once
// A read-only memory map of a whole file. Large caches are mapped rather than read:
// on this project's machines a first touch of fresh anonymous memory costs ~15 us per
// 4 KiB page, so copying a 75 MB file into a vector takes ~300 ms, while a populated map
// of the page cache takes ~15 ms.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace headcast {

class MappedFile {
 public:
  // Throws Error naming the file if it cannot be opened or mapped.
  static std::shared_ptr<const MappedFile> open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  MappedFile() = default;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace headcast
