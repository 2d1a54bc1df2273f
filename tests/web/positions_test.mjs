// The page's INT16_DELTA decoder (web/src/positions.js) against the worked example of
// proto/headcast/v1/headcast.proto (also tests/service/wire/position_codec_test.cpp), raw and
// deflated (node's zlib makes the RFC 1950 stream the daemon sends).
import assert from 'node:assert/strict';
import { deflateSync } from 'node:zlib';
import { decodePositions, INT16_DELTA, FLOAT32 } from '../../web/src/positions.js';

const raw = Uint8Array.from([0xf6, 0x0a, 0x0a, 0x00, 0x00, 0x00, 0xe2, 0x3c, 0xe2,
                             0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0xff, 0x00, 0xff]);
const base = [1, 2, 3, 4, 5, 6, 7, 8, 9];
// q x: -10 0 10, y: 0 0 0, z: -30 30 0, scale 1e-5, offset 0.5 mm on x.
const expected = [1 + 0.0005 - 10e-5, 2, 3 - 30e-5, 4 + 0.0005, 5, 6 + 30e-5, 7 + 0.0005 + 10e-5, 8, 9];
const mesh = { encoding: INT16_DELTA, positions: raw, scale: [1e-5, 1e-5, 1e-5], offset: [0.0005, 0, 0], deflated: false };

function near(got, want) {
  assert.equal(got.length, want.length);
  for (let i = 0; i < want.length; ++i) assert.ok(Math.abs(got[i] - want[i]) < 1e-6, `value ${i}: ${got[i]} != ${want[i]}`);
}

near(await decodePositions(mesh, base, 3), expected);
near(await decodePositions({ ...mesh, positions: new Uint8Array(deflateSync(raw)), deflated: true }, base, 3), expected);
await assert.rejects(decodePositions({ ...mesh, positions: raw.subarray(0, 17) }, base, 3), /17 bytes/);
await assert.rejects(decodePositions(mesh, base.slice(0, 6), 3), /base positions/);
const f = new Float32Array([0.5, -1.25, 2]);
near(await decodePositions({ encoding: FLOAT32, positions: new Uint8Array(f.buffer) }, null, 1), [0.5, -1.25, 2]);
console.log('positions_test: ok');
