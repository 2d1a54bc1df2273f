#!/usr/bin/python3
"""Fails on an #include that crosses the project's layers the wrong way.

The layers of core/ and what each may use are written once, in core/layers.txt (the same
file core/CMakeLists.txt builds its libraries from). A file in core/<layer>/ may include
core/<other>/ only where <other> is <layer> itself or is named for <layer> there, directly
or through the layers it names. Besides:
  - core/ knows nothing of gRPC, Protobuf, the generated headcast.v1 types, V4L2 or the
    service, capture, client, tools and tests trees;
  - dlib's headers are included in core/landmarks/dlib_*.cpp only (they compile slowly);
  - capture/ knows nothing of faces: of core/ it may include core/common/ only.

Usage: tools/check_layers.py [ROOT]   (ROOT: the repository, default: this script's).
Exit status 0 when every include is allowed, 1 with one line per violation otherwise.
"""
import pathlib
import re
import sys

SOURCE_SUFFIXES = {".h", ".hpp", ".cpp", ".cc"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
LAYER_LINE = re.compile(r"^([a-z0-9_]+):(.*)$")

# What core/ must never include, whatever the layer: (prefix or pattern, why).
CORE_FORBIDDEN = [
    (re.compile(r"^(service|capture|client|proto|tools|tests|bench)/"), "core/ may not use the {0} tree"),
    (re.compile(r"^headcast/v1/|\.pb\.h$"), "generated proto types stay in service/ and client/"),
    (re.compile(r"^(grpc|grpcpp|grpc\+\+)/"), "core/ knows nothing of gRPC"),
    (re.compile(r"^google/protobuf/"), "core/ knows nothing of Protobuf"),
    (re.compile(r"^linux/videodev2\.h$"), "core/ knows nothing of V4L2"),
]
DLIB = re.compile(r"^dlib/")
DLIB_HOME = re.compile(r"^core/landmarks/dlib_[^/]*\.cpp$")


def read_layers(root):
    """core/layers.txt as {layer: set of layers it names}, in file order; errors for lines
    that name a layer not above them (which would allow a cycle)."""
    layers, errors = {}, []
    path = root / "core" / "layers.txt"
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        match = LAYER_LINE.match(line)
        if not match:
            errors.append(f"core/layers.txt:{number}: not 'layer: layers it uses': {raw!r}")
            continue
        layer, deps = match.group(1), match.group(2).split()
        for dep in deps:
            if dep not in layers:
                errors.append(f"core/layers.txt:{number}: '{layer}' names '{dep}', which is not a layer above it")
        layers[layer] = set(deps)
    return layers, errors


def allowed_layers(layers):
    """Each layer with everything it may use: itself and the closure of what it names."""
    closure = {}
    for layer, deps in layers.items():  # file order: every dep is already closed
        reach = {layer}
        for dep in deps:
            reach |= closure.get(dep, {dep})
        closure[layer] = reach
    return closure


def includes(path):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        match = INCLUDE.match(line)
        if match:
            yield number, match.group(1)


def sources(folder):
    return sorted(p for p in folder.rglob("*") if p.suffix in SOURCE_SUFFIXES and p.is_file())


def check(root):
    root = pathlib.Path(root).resolve()
    layers, errors = read_layers(root)
    allowed = allowed_layers(layers)
    core = root / "core"

    for folder in sorted(p for p in core.iterdir() if p.is_dir()):
        layer = folder.name
        used = set()
        for path in sources(folder):
            rel = path.relative_to(root).as_posix()
            for number, target in includes(path):
                where = f"{rel}:{number}: includes {target}"
                for pattern, why in CORE_FORBIDDEN:
                    match = pattern.search(target)
                    if match:
                        errors.append(f"{where}: {why.format(match.group(1) if match.groups() else '')}")
                if DLIB.match(target) and not DLIB_HOME.match(rel):
                    errors.append(f"{where}: dlib's headers belong in core/landmarks/dlib_*.cpp only")
                parts = target.split("/")
                if parts[0] != "core" or len(parts) < 3:
                    continue
                other = parts[1]
                used.add(other)
                if layer in allowed and other not in allowed[layer]:
                    named = " ".join(sorted(layers[layer])) or "nothing"
                    errors.append(f"{where}: layer '{layer}' may not use '{other}' "
                                  f"(core/layers.txt: {layer}: {named})")
        if layer not in layers:
            suggestion = " ".join(d for d in layers if d in used - {layer})
            errors.append(f"core/{layer}/ is not in core/layers.txt: add the line "
                          f"'{layer}: {suggestion}' where it belongs")

    for path in sources(root / "capture"):
        rel = path.relative_to(root).as_posix()
        for number, target in includes(path):
            if target.startswith("core/") and not target.startswith("core/common/"):
                errors.append(f"{rel}:{number}: includes {target}: capture/ knows nothing of faces "
                              "(of core/ it may use core/common/ only)")
            if DLIB.match(target):
                errors.append(f"{rel}:{number}: includes {target}: capture/ knows nothing of faces")
    return errors


def main(argv):
    root = argv[1] if len(argv) > 1 else pathlib.Path(__file__).resolve().parent.parent
    errors = check(root)
    for error in errors:
        print(error)
    if errors:
        print(f"check_layers: {len(errors)} include(s) across the layers the wrong way", file=sys.stderr)
        return 1
    print("check_layers: every include of core/ and capture/ follows core/layers.txt")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
