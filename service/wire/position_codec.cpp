#include "service/wire/position_codec.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/common/error.h"

namespace headcast::wire {
namespace {

std::string deflate_bytes(const std::string& in) {
  uLongf size = compressBound(in.size());
  std::string out(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(in.data()), in.size(), 6) !=
      Z_OK)
    throw Error("mesh encoding: deflate failed");
  out.resize(size);
  return out;
}

std::string inflate_bytes(const std::string& in, size_t expected) {
  std::string out(expected, '\0');
  uLongf size = expected;
  if (uncompress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(in.data()), in.size()) !=
          Z_OK ||
      size != expected)
    throw Error("mesh update: the deflated positions are corrupt");
  return out;
}

// Per axis offset and scale so that values map onto [-32767, 32767].
void fit_range(const std::vector<float>& v, float min_step, std::array<float, 3>& scale, std::array<float, 3>& offset) {
  for (int a = 0; a < 3; ++a) {
    float lo = 0, hi = 0;
    if (v.size() >= 3) lo = hi = v[a];
    for (size_t i = a; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    offset[a] = 0.5f * (lo + hi);
    scale[a] = std::max({min_step, (hi - lo) / 65534.f, 1e-12f});
  }
}

int16_t quantise(float x, float offset, float scale) {
  return static_cast<int16_t>(std::clamp(std::lround((x - offset) / scale), -32767L, 32767L));
}

}  // namespace

EncodedPositions encode_positions(const std::vector<float>& positions, const std::vector<float>& base,
                                  Encoding encoding) {
  EncodedPositions e;
  e.encoding = encoding;
  const size_t n = positions.size() / 3;
  if (encoding == Encoding::kFloat32) {
    e.bytes.assign(reinterpret_cast<const char*>(positions.data()), positions.size() * sizeof(float));
    return e;
  }
  if (encoding == Encoding::kInt16) {
    fit_range(positions, 0.f, e.scale, e.offset);
    e.bytes.resize(positions.size() * 2);
    for (size_t i = 0; i < positions.size(); ++i) {
      const int16_t q = quantise(positions[i], e.offset[i % 3], e.scale[i % 3]);
      std::memcpy(&e.bytes[2 * i], &q, 2);  // little-endian hosts only (x86, ARM)
    }
    return e;
  }
  if (base.size() != positions.size()) throw Error("mesh encoding: base positions do not match");
  std::vector<float> d(positions.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = positions[i] - base[i];
  fit_range(d, kDeltaStepM, e.scale, e.offset);
  std::string raw(positions.size() * 2, '\0');
  for (int a = 0; a < 3; ++a) {
    int16_t prev = 0;
    for (size_t i = 0; i < n; ++i) {
      const int16_t q = quantise(d[3 * i + a], e.offset[a], e.scale[a]);
      const auto diff = static_cast<uint16_t>(static_cast<uint16_t>(q) - static_cast<uint16_t>(prev));
      prev = q;
      const size_t k = a * n + i;
      raw[k] = static_cast<char>(diff & 0xff);
      raw[positions.size() + k] = static_cast<char>(diff >> 8);
    }
  }
  std::string packed = deflate_bytes(raw);
  e.deflated = packed.size() < raw.size();
  e.bytes = e.deflated ? std::move(packed) : std::move(raw);
  return e;
}

std::vector<float> decode_positions(const EncodedPositions& e, const std::vector<float>& base, size_t num_positions) {
  const size_t count = num_positions * 3;
  std::vector<float> out(count);
  if (e.encoding == Encoding::kFloat32) {
    if (e.bytes.size() != count * sizeof(float)) throw Error("mesh update: wrong number of float32 positions");
    std::memcpy(out.data(), e.bytes.data(), e.bytes.size());
    return out;
  }
  if (e.encoding == Encoding::kInt16) {
    if (e.bytes.size() != count * 2) throw Error("mesh update: wrong number of int16 positions");
    for (size_t i = 0; i < count; ++i) {
      int16_t q;
      std::memcpy(&q, &e.bytes[2 * i], 2);
      out[i] = e.offset[i % 3] + e.scale[i % 3] * q;
    }
    return out;
  }
  if (e.encoding != Encoding::kInt16Delta) throw Error("mesh update: unknown position encoding");
  if (base.size() != count) throw Error("mesh update: the topology's base positions do not match");
  const std::string raw = e.deflated ? inflate_bytes(e.bytes, count * 2) : e.bytes;
  if (raw.size() != count * 2) throw Error("mesh update: wrong number of int16 positions");
  for (int a = 0; a < 3; ++a) {
    uint16_t q = 0;
    for (size_t i = 0; i < num_positions; ++i) {
      const size_t k = a * num_positions + i;
      const auto diff = static_cast<uint16_t>(static_cast<uint8_t>(raw[k]) | (static_cast<uint8_t>(raw[count + k]) << 8));
      q = static_cast<uint16_t>(q + diff);
      out[3 * i + a] = base[3 * i + a] + e.offset[a] + e.scale[a] * static_cast<int16_t>(q);
    }
  }
  return out;
}

}  // namespace headcast::wire
