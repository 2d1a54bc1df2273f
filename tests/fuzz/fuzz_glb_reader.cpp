// libFuzzer: the GLB reader the tests use to read our avatars back (tinygltf's
// LoadBinaryFromMemory, tests/core/io/export_tinygltf_test.cpp). Its implementation is
// compiled into this target, so the fuzzer sees its branches. Images stay undecoded (the
// tests do not decode them either).
#include <fstream>  // tiny_gltf.h uses std::ofstream even with TINYGLTF_NO_FS

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace {

uint32_t le32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // GLB is little-endian, as this machine
}

// Debian 12's tinygltf (2.8) checks a BIN chunk's length against the file's without the
// chunk's own 8-byte header, so a chunk that claims up to 8 bytes more than the file holds
// passes and ParseBuffer copies past the end of the input (found by this fuzzer on
// 2026-12-24: tests/fuzz/corpus/fuzz_glb_reader/bin_chunk_past_the_end.glb). The reader is
// third-party and only reads our own avatars back in tests; this check, the one tinygltf
// misses, keeps the rest of it under the fuzzer.
bool bin_chunk_fits(const uint8_t* data, size_t size) {
  if (size < 20) return true;  // tinygltf rejects it
  const uint64_t length = le32(data + 8), json_end = 20ull + le32(data + 12);
  if (length > size || json_end + 8 > length) return true;  // tinygltf rejects or has no BIN chunk
  return json_end + 8 + le32(data + json_end) <= length;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!bin_chunk_fits(data, size)) return 0;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  tinygltf::Model model;
  std::string err, warn;
  loader.LoadBinaryFromMemory(&model, &err, &warn, data, static_cast<unsigned int>(size));
  return 0;
}
