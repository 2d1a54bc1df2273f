// MeshUpdate.positions -> Float32Array of metres (proto/headcast/v1/headcast.proto,
// PositionEncoding; the C++ side is service/wire/position_codec.cpp). No three.js here, so
// node can test it against the proto's own worked example (tests/web/positions_test.mjs).

export const FLOAT32 = 1, INT16 = 2, INT16_DELTA = 3;

// zlib (RFC 1950) bytes -> bytes, with the browser's own DecompressionStream.
export async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

// mesh: a decoded MeshUpdate (encoding, positions, scale, offset, deflated); base: the
// Topology's base_positions (3n floats); n: Topology.num_positions.
export async function decodePositions(mesh, base, n) {
  const count = 3 * n;
  const enc = mesh.encoding || INT16_DELTA;
  const out = new Float32Array(count);
  let bytes = mesh.positions;
  if (enc === FLOAT32) {
    if (bytes.length !== 4 * count) throw new Error(`mesh update: ${bytes.length} bytes for ${n} float32 positions`);
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    for (let i = 0; i < count; ++i) out[i] = view.getFloat32(4 * i, true);
    return out;
  }
  const scale = mesh.scale, offset = mesh.offset;
  if (!scale || scale.length !== 3 || !offset || offset.length !== 3) throw new Error('mesh update: scale and offset need 3 values each');
  if (enc === INT16) {
    if (bytes.length !== 2 * count) throw new Error(`mesh update: ${bytes.length} bytes for ${n} int16 positions`);
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    for (let i = 0; i < count; ++i) out[i] = offset[i % 3] + scale[i % 3] * view.getInt16(2 * i, true);
    return out;
  }
  if (enc !== INT16_DELTA) throw new Error(`mesh update: unknown position encoding ${enc}`);
  if (!base || base.length !== count) throw new Error('mesh update: the topology\'s base positions do not match');
  if (mesh.deflated) bytes = await inflate(bytes);
  if (bytes.length !== 2 * count) throw new Error(`mesh update: ${bytes.length} bytes for ${n} int16 delta positions`);
  // Planar, differenced, byte-split: low bytes of all 3n differences, then the high bytes;
  // each axis plane is a running uint16 sum read back as int16.
  for (let a = 0; a < 3; ++a) {
    let q = 0;
    for (let i = 0; i < n; ++i) {
      const k = a * n + i;
      q = (q + (bytes[k] | (bytes[count + k] << 8))) & 0xffff;
      const s = q >= 0x8000 ? q - 0x10000 : q;
      out[3 * i + a] = base[3 * i + a] + offset[a] + scale[a] * s;
    }
  }
  return out;
}
