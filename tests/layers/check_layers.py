#!/usr/bin/env python3
"""Checks that #include lines point one way between the layers of the tree.

core <- scene <- io, accel <- render <- cli: a file may include its own layer
and the layers below it; io and accel are siblings and never include each
other; accel never names a concrete shape (it reaches them through
Object3D's interface); a layer's internal headers (src/LAYER/x.h, included as
"LAYER/x.h") are included only from that layer.

usage: check_layers.py ROOT    (prints each violation; exit 1 when any)
"""
import pathlib
import re
import sys

RANK = {"core": 0, "scene": 1, "io": 2, "accel": 2, "render": 3, "cli": 4}
SIBLINGS = {("io", "accel"), ("accel", "io")}
CONCRETE_SHAPES = {"scene/sphere.h", "scene/plane.h", "scene/triangle.h", "scene/mesh.h"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of(path, root):
    """The layer a source file belongs to, from its folder; None outside the layers."""
    parts = path.relative_to(root).parts
    if parts[:2] == ("include", "raycast") and len(parts) > 3:
        return parts[2]
    if parts[0] == "src" and len(parts) > 2:
        return parts[1]
    return None


def target_of(name):
    """(layer, header) an include names, or None for a file of the same folder."""
    match = re.match(r"(?:raycast/)?(core|scene|io|accel|render|cli)/(.+)$", name)
    return (match.group(1), match.group(0).removeprefix("raycast/")) if match else None


def violations(root):
    for path in sorted(root.glob("include/**/*.h")) + sorted(root.glob("src/**/*.[ch]*")):
        source = layer_of(path, root)
        if source is None:
            yield f"{path.relative_to(root)}: outside every layer folder"
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            target = match and target_of(match.group(1))
            if not target:
                continue
            layer, header = target
            where = f"{path.relative_to(root)}:{number}"
            internal = not match.group(1).startswith("raycast/")
            if RANK[layer] > RANK[source] or (source, layer) in SIBLINGS:
                yield f"{where}: {source} includes {match.group(1)} from {layer}, a layer above or beside it"
            elif internal and layer != source:
                yield f"{where}: {match.group(1)} is internal to {layer}"
            elif source == "accel" and header in CONCRETE_SHAPES:
                yield f"{where}: accel names the concrete shape {header}; use Object3D's interface"


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    found = list(violations(root))
    for v in found:
        print(v)
    print(f"{len(found)} include(s) against the layer order" if found else "layers: every include points down")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
