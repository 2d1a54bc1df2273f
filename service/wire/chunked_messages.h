#pragma once
// Textures and GLBs go out in pieces: one gRPC message of at most kChunkBytes each, so
// that no message nears gRPC's default 4 MiB receive limit. The daemon and the relay cut
// them here, the same way: pieces in order, each with its offset and the total size, and
// a texture's last piece marked `last`.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headcast/v1/headcast.pb.h"

namespace headcast::wire {

constexpr size_t kChunkBytes = size_t{1} << 20;

// Calls send(offset, pointer, size) for each piece of data[0, size), in order, each at most
// chunk_bytes; stops and returns false as soon as a send returns false. No bytes, no piece.
template <typename Send>
bool send_in_chunks(const void* data, size_t size, size_t chunk_bytes, Send&& send) {
  const char* bytes = static_cast<const char*>(data);
  for (size_t off = 0; off < size; off += chunk_bytes) {
    const size_t n = size - off < chunk_bytes ? size - off : chunk_bytes;
    if (!send(off, bytes + off, n)) return false;
  }
  return true;
}

// One material's texture as AvatarUpdate messages of `session`, handed to write(update).
template <typename Write>
bool write_texture_chunks(const std::string& session, uint64_t version, const std::string& material,
                          const std::string& mime, const void* data, size_t size,
                          size_t chunk_bytes, Write&& write) {
  return send_in_chunks(data, size, chunk_bytes, [&](size_t off, const char* piece, size_t n) {
    v1::AvatarUpdate u;
    u.set_session_id(session);
    v1::TextureChunk* c = u.mutable_texture();
    c->set_version(version);
    c->set_material(material);
    c->set_mime(mime);
    c->set_total_size(size);
    c->set_offset(off);
    c->set_data(piece, n);
    c->set_last(off + n >= size);
    return write(u);
  });
}

}  // namespace headcast::wire
