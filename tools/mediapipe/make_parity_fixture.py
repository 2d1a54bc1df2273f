"""Writes the expected outputs of the MediaPipe parity fixture (tests/data/mediapipe/):
the original .tflite graphs run by tools/mediapipe/tflite_numpy.py on the fixture's PNG
inputs (made by the make_parity_inputs tool).

Usage: make_parity_fixture.py ASSETS_DIR FIXTURE_DIR
  ASSETS_DIR holds face_landmark.tflite and face_detection_short_range.tflite
  (extract_assets.py). For every NAME_192.png / NAME_128.png in FIXTURE_DIR this writes
    NAME_landmarks.txt  the landmark network's 1404 outputs (x y z per line, input pixels
                        of the 192x192 crop) and last line the face-presence logit;
    NAME_blazeface.txt  BlazeFace's 896 classification logits ("anchor score" per line),
                        then the 16 regressor values of the 8 highest-scoring anchors
                        ("anchor r0 .. r15" per line, after a line "regressors").
Input tensors as MediaPipe builds them: RGB, landmarks in [0, 1] (v / 255), BlazeFace in
[-1, 1] (v / 127.5 - 1), computed in float32 exactly as the C++ test does.
"""
import glob
import os
import struct
import sys
import zlib

import numpy as np

import tflite_numpy
from tflite_model import Model


def read_png(path):
    """An 8-bit RGB or BGR-written PNG (colour type 2, not interlaced) as HxWx3 uint8 RGB."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    i, idat, header = 8, b"", None
    while i < len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        i += 12 + n
    w, h, depth, colour, _, _, interlace = header
    if depth != 8 or colour != 2 or interlace:
        raise ValueError(f"{path}: only 8-bit RGB, non-interlaced PNGs are read")
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    out = np.zeros((h, 3 * w), np.int32)
    bpp = 3
    for y in range(h):
        ftype, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        prev = out[y - 1] if y else np.zeros(3 * w, np.int32)
        row = np.zeros(3 * w, np.int32)
        if ftype == 0:
            row = line
        elif ftype == 2:
            row = (line + prev) & 255
        else:
            for x in range(3 * w):
                a = row[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                if ftype == 1:
                    pred = a
                elif ftype == 3:
                    pred = (a + b) // 2
                elif ftype == 4:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                else:
                    raise ValueError(f"{path}: PNG filter {ftype}")
                row[x] = (line[x] + pred) & 255
        out[y] = row
    return out.reshape(h, w, 3).astype(np.uint8)


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    assets, fixture = argv[1], argv[2]
    landmark = Model(open(os.path.join(assets, "face_landmark.tflite"), "rb").read())
    blazeface = Model(open(os.path.join(assets, "face_detection_short_range.tflite"), "rb").read())
    for path in sorted(glob.glob(os.path.join(fixture, "*_192.png"))):
        name = os.path.basename(path)[:-len("_192.png")]
        rgb = read_png(path)
        x = rgb.astype(np.float32) / np.float32(255)
        points, presence = tflite_numpy.run(landmark, [x[None]])
        with open(os.path.join(fixture, f"{name}_landmarks.txt"), "w") as f:
            for p in points.reshape(468, 3):
                f.write(f"{p[0]:.5f} {p[1]:.5f} {p[2]:.5f}\n")
            f.write(f"{presence.reshape(-1)[0]:.5f}\n")

        rgb = read_png(os.path.join(fixture, f"{name}_128.png"))
        x = rgb.astype(np.float32) / np.float32(127.5) - np.float32(1)
        regressors, scores = tflite_numpy.run(blazeface, [x[None]])
        regressors, scores = regressors.reshape(896, 16), scores.reshape(896)
        with open(os.path.join(fixture, f"{name}_blazeface.txt"), "w") as f:
            for k, s in enumerate(scores):
                f.write(f"{k} {s:.5f}\n")
            f.write("regressors\n")
            for k in np.argsort(-scores)[:8]:
                f.write(f"{k} " + " ".join(f"{v:.5f}" for v in regressors[k]) + "\n")
        print(name, "presence logit", float(presence.reshape(-1)[0]), "best BlazeFace logit",
              float(scores.max()))


if __name__ == "__main__":
    main(sys.argv)
