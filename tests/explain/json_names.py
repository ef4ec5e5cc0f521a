"""explain --json is strict JSON (RFC 8259: UTF-8) whatever the file names:
a mesh named in UTF-8 keeps its name, and a byte of a name that is no part
of a UTF-8 character comes out as U+FFFD.

usage: json_names.py RAYCAST WORK"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import report  # noqa: E402

CAMERA = b"PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 20 height 20 }\n"


def main():
    raycast, work = sys.argv[1], os.fsencode(sys.argv[2])
    os.makedirs(work, exist_ok=True)
    failures = []
    # (the mesh's file name, the name explain must give)
    for name, shown in ((b"\xff\xfe.obj", "\ufffd\ufffd.obj"), (b"\xed\xa0\x80.obj", "\ufffd\ufffd\ufffd.obj"),
                        ("é€😀.obj".encode(), "é€😀.obj"), (b"a\xc3.obj", "a\ufffd.obj")):
        with open(os.path.join(work, name), "wb") as f:
            f.write(b"v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
        scene = os.path.join(work, b"scene.txt")
        with open(scene, "wb") as f:
            f.write(CAMERA + b"Materials { numMaterials 1 Material { } }\n"
                    b"Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file " + name + b" } }\n")
        out = subprocess.run([os.fsencode(raycast), b"explain", b"--json", scene, b"10", b"10"],
                             capture_output=True, check=True).stdout
        try:
            text = json.loads(out.decode("utf-8"))["samples"][0]["objects"][0]["path_text"]
        except (UnicodeDecodeError, ValueError) as e:
            failures.append("%r: not strict JSON: %s" % (name, e))
            continue
        if not text.endswith(shown):
            failures.append("%r: path_text %r does not end with %r" % (name, text, shown))
    return report(failures, "4 file names")


if __name__ == "__main__":
    sys.exit(main())
