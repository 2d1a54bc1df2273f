#include "core/common/binary_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/error.h"

namespace headcast {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  // Plain POSIX reads: several times faster than an ifstream for files of tens of MB.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error("cannot open '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error("cannot read '" + path + "': not a regular file");
  }
  std::vector<uint8_t> bytes(static_cast<size_t>(st.st_size));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      throw Error("cannot read '" + path + "': " + (n == 0 ? std::string("short read") : std::strerror(e)));
    }
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  return bytes;
}

template <typename T>
std::vector<T> read_raw_array(const std::string& path, long expected_count) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error("cannot open '" + path + "': " + std::strerror(errno));
  const std::streamsize size = in.tellg();
  if (size < 0 || size % static_cast<std::streamsize>(sizeof(T)) != 0)
    throw Error("'" + path + "' has " + std::to_string(size) + " bytes, not a multiple of " +
                std::to_string(sizeof(T)));
  const long count = static_cast<long>(size / static_cast<std::streamsize>(sizeof(T)));
  if (expected_count >= 0 && count != expected_count)
    throw Error("'" + path + "' holds " + std::to_string(count) + " values, expected " +
                std::to_string(expected_count));
  std::vector<T> out(static_cast<size_t>(count));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(out.data()), size))
    throw Error("cannot read '" + path + "': short read");
  return out;
}

template std::vector<float> read_raw_array<float>(const std::string&, long);
template std::vector<int32_t> read_raw_array<int32_t>(const std::string&, long);
template std::vector<int16_t> read_raw_array<int16_t>(const std::string&, long);
template std::vector<uint8_t> read_raw_array<uint8_t>(const std::string&, long);

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw Error("cannot create '" + tmp + "': " + std::strerror(errno));
  const size_t written = size == 0 ? 0 : std::fwrite(data, 1, size, f);
  const int write_errno = errno;
  bool ok = written == size;
  ok = (std::fflush(f) == 0) && ok;
  ok = (::fsync(::fileno(f)) == 0) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw Error("cannot write '" + path + "': " +
                std::strerror(write_errno != 0 ? write_errno : EIO));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw Error("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(e));
  }
}

}  // namespace headcast
