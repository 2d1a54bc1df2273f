// An encoded image's width and height from its header, before decoding it: PNG's IHDR
// chunk, or a JPEG's start-of-frame marker. The avatar view decides from it whether to
// decode at a smaller size (web/src/avatar_view.js, software WebGL). No DOM here, so node
// tests it on the repository's own images (tests/web/image_size_test.mjs).

// bytes: Uint8Array. Returns { width, height }, or null for anything it cannot read.
export function imageSize(bytes) {
  const b = bytes, n = b.length;
  const u16 = (i) => (b[i] << 8) | b[i + 1];
  const u32 = (i) => ((b[i] << 24) | (b[i + 1] << 16) | (b[i + 2] << 8) | b[i + 3]) >>> 0;
  // PNG: the 8-byte signature, then IHDR (length 13, "IHDR", width, height).
  if (n >= 24 && b[0] === 0x89 && b[1] === 0x50 && b[2] === 0x4e && b[3] === 0x47 &&
      b[12] === 0x49 && b[13] === 0x48 && b[14] === 0x44 && b[15] === 0x52)
    return { width: u32(16), height: u32(20) };
  // JPEG: SOI, then segments (FF marker, 2-byte length) up to a SOFn (C0-CF but C4, C8, CC),
  // whose body is precision, height, width.
  if (n < 4 || b[0] !== 0xff || b[1] !== 0xd8) return null;
  let i = 2;
  while (i + 4 <= n) {
    if (b[i] !== 0xff) return null;
    const marker = b[i + 1];
    if (marker === 0xff) { ++i; continue; }  // fill bytes
    if (marker === 0xd9 || marker === 0xda) return null;  // end of image, or scan data first
    const length = u16(i + 2);
    if (marker >= 0xc0 && marker <= 0xcf && marker !== 0xc4 && marker !== 0xc8 && marker !== 0xcc)
      return i + 9 <= n ? { width: u16(i + 7), height: u16(i + 5) } : null;
    if (length < 2) return null;
    i += 2 + length;
  }
  return null;
}
