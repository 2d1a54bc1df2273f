// web/src/image_size.js on the repository's own images, whose sizes `file` reports:
// the sample stills (JPEG, 640x480) and the README's screenshots (PNG, 1280x720 and
// 640x480); a cut header and non-images give null, not a wrong size.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { imageSize } from '../../web/src/image_size.js';

const root = path.join(path.dirname(new URL(import.meta.url).pathname), '../..');
const read = (p) => new Uint8Array(fs.readFileSync(path.join(root, p)));

assert.deepEqual(imageSize(read('data/samples/frontal.jpg')), { width: 640, height: 480 });
assert.deepEqual(imageSize(read('docs/screenshots/kiosk.png')), { width: 1280, height: 720 });
assert.deepEqual(imageSize(read('docs/screenshots/viewer.png')), { width: 640, height: 480 });
// Width and height are not swapped: a portrait header made by hand (SOF0: 8 bits, height 300, width 200).
const sof = Uint8Array.from([0xff, 0xd8, 0xff, 0xe0, 0x00, 0x04, 0x00, 0x00, 0xff, 0xc0, 0x00, 0x11, 0x08, 0x01, 0x2c, 0x00, 0xc8, 0x03]);
assert.deepEqual(imageSize(sof), { width: 200, height: 300 });
const jpeg = read('data/samples/frontal.jpg');
assert.equal(imageSize(jpeg.subarray(0, 20)), null);
assert.equal(imageSize(Uint8Array.from([1, 2, 3])), null);
assert.equal(imageSize(new TextEncoder().encode('not an image at all, just some text')), null);
console.log('ok: image sizes from PNG and JPEG headers');
