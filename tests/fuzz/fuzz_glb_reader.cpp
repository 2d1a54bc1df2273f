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

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  tinygltf::Model model;
  std::string err, warn;
  loader.LoadBinaryFromMemory(&model, &err, &warn, data, static_cast<unsigned int>(size));
  return 0;
}
