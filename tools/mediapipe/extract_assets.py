"""Takes MediaPipe's face models out of the npm package @mediapipe/face_mesh.

Usage: extract_assets.py PACKAGE_DIR OUT_DIR

PACKAGE_DIR is the unpacked npm package. Its face_mesh_solution_packed_assets.data holds
several files back to back; face_mesh_solution_packed_assets_loader.js lists them as
{"filename": ..., "start": N, "end": M}. This writes, under OUT_DIR:
  face_landmark.tflite, face_detection_short_range.tflite,
  canonical_face.binarypb   geometry_pipeline_metadata_landmarks.binarypb as it is,
  canonical_face.obj        its canonical mesh: 468 vertices (cm), UVs, 898 triangles,
  canonical_face_weights.txt MediaPipe's Procrustes reference points: "landmark_id weight",
  offsets.txt               "name start end" of every extracted file (for the README).
"""
import json
import os
import re
import struct
import sys

WANTED = {
    "face_landmark.tflite": "face_landmark.tflite",
    "face_detection_short_range.tflite": "face_detection_short_range.tflite",
    "geometry_pipeline_metadata_landmarks.binarypb": "canonical_face.binarypb",
}


def packed_files(loader_js):
    """[(basename, start, end)] from the loader's file list."""
    found = re.findall(r'"filename"\s*:\s*"([^"]+)"\s*,\s*"start"\s*:\s*(\d+)\s*,\s*"end"\s*:\s*(\d+)',
                       loader_js)
    return [(os.path.basename(f), int(a), int(b)) for f, a, b in found]


def _varint(b, i):
    value, shift = 0, 0
    while True:
        c = b[i]
        i += 1
        value |= (c & 0x7F) << shift
        shift += 7
        if c < 0x80:
            return value, i


def proto_fields(b):
    """A protobuf message as [(field, wire_type, value)] (value: int, or bytes)."""
    i, out = 0, []
    while i < len(b):
        key, i = _varint(b, i)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(b, i)
        elif wire == 1:
            value, i = b[i:i + 8], i + 8
        elif wire == 2:
            n, i = _varint(b, i)
            value, i = b[i:i + n], i + n
        elif wire == 5:
            value, i = b[i:i + 4], i + 4
        else:
            raise ValueError(f"protobuf wire type {wire} is not supported")
        out.append((field, wire, value))
    return out


def canonical_geometry(binarypb):
    """(vertices [(x,y,z,u,v)], triangles [(a,b,c)], weights [(id, w)]) of
    mediapipe.face_geometry.GeometryPipelineMetadata: field 1 canonical_mesh (Mesh3d:
    1 vertex_type, 2 primitive_type, 3 vertex_buffer float, 4 index_buffer uint32), field 2
    procrustes_landmark_basis ({1 landmark_id, 2 weight}). The floats are stored as
    separate (not packed) fields."""
    floats, indices, weights = [], [], []
    for field, wire, value in proto_fields(binarypb):
        if field == 1 and wire == 2:
            for f, w, v in proto_fields(value):
                if f == 1 and v != 0:
                    raise ValueError("canonical mesh: vertex type is not VERTEX_PT")
                if f == 2 and v != 0:
                    raise ValueError("canonical mesh: primitive type is not TRIANGLE")
                if f == 3:
                    if w == 5:
                        floats.append(struct.unpack("<f", v)[0])
                    else:  # packed
                        floats.extend(struct.unpack(f"<{len(v) // 4}f", v))
                if f == 4:
                    if w == 0:
                        indices.append(v)
                    else:
                        j = 0
                        while j < len(v):
                            x, j = _varint(v, j)
                            indices.append(x)
        elif field == 2 and wire == 2:
            ref = {f: v for f, w, v in proto_fields(value)}
            weights.append((ref.get(1, 0), struct.unpack("<f", ref[2])[0]))
    if len(floats) % 5 or len(indices) % 3:
        raise ValueError("canonical mesh: buffer sizes are not whole vertices / triangles")
    vertices = [tuple(floats[k:k + 5]) for k in range(0, len(floats), 5)]
    triangles = [tuple(indices[k:k + 3]) for k in range(0, len(indices), 3)]
    return vertices, triangles, weights


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    pkg, out = argv[1], argv[2]
    with open(os.path.join(pkg, "face_mesh_solution_packed_assets_loader.js")) as f:
        listing = packed_files(f.read())
    with open(os.path.join(pkg, "face_mesh_solution_packed_assets.data"), "rb") as f:
        data = f.read()
    os.makedirs(out, exist_ok=True)
    offsets = []
    for name, start, end in listing:
        if name not in WANTED:
            continue
        if not 0 <= start < end <= len(data):
            raise ValueError(f"{name}: offsets {start}..{end} outside the {len(data)}-byte file")
        with open(os.path.join(out, WANTED[name]), "wb") as f:
            f.write(data[start:end])
        offsets.append((name, start, end))
    missing = set(WANTED) - {n for n, _, _ in offsets}
    if missing:
        raise ValueError(f"not in the package: {sorted(missing)}")
    with open(os.path.join(out, "offsets.txt"), "w") as f:
        for name, start, end in offsets:
            f.write(f"{name} {start} {end}\n")

    with open(os.path.join(out, "canonical_face.binarypb"), "rb") as f:
        vertices, triangles, weights = canonical_geometry(f.read())
    if len(vertices) != 468:
        raise ValueError(f"canonical mesh has {len(vertices)} vertices, expected 468")
    with open(os.path.join(out, "canonical_face.obj"), "w") as f:
        f.write("# MediaPipe canonical face geometry (cm), from "
                "geometry_pipeline_metadata_landmarks.binarypb; vertex i = landmark i\n")
        for x, y, z, _, _ in vertices:
            f.write(f"v {x:.6f} {y:.6f} {z:.6f}\n")
        for _, _, _, u, v in vertices:
            f.write(f"vt {u:.6f} {v:.6f}\n")
        for a, b, c in triangles:
            f.write(f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}\n")
    with open(os.path.join(out, "canonical_face_weights.txt"), "w") as f:
        f.write("# MediaPipe's Procrustes reference points: landmark_id weight\n")
        for i, w in weights:
            f.write(f"{i} {w:.6f}\n")


if __name__ == "__main__":
    main(sys.argv)
