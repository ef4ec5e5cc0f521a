#!/usr/bin/env python3
"""Text details of scene and OBJ files, through the command line.

A UTF-8 byte-order mark at the start of a scene or an OBJ file is skipped,
with columns counted as if it were not there; LF, CR and CRLF line ends all
count lines in both readers; a NUL or other control byte in an obj_file path
is refused at that word (a NUL would cut the path short and load another
file), shown escaped. A camera direction of any finite size renders as the
plain one (1e308 1e308 -1e308 as 1 1 -1), and a denormal one either renders
as its direction or is refused at the direction's line, never at up's.
Usage: text_details.py RAYCAST WORKDIR
"""
import os
import shutil
import subprocess
import sys

raycast, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []

BOM = b"\xef\xbb\xbf"
CAMERA = b"PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 4 height 4 }"
TRIANGLE = b"v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n"


def scene(mesh_path, *, camera=CAMERA):
    """Five lines; the obj_file word is at line 5, column 25."""
    return b"\n".join([camera, b"Materials { numMaterials 1 Material { } }", b"Group { numObjects 1",
                       b"MaterialIndex 0", b"TriangleMesh { obj_file " + mesh_path + b" }", b"}", b""])


def write(name, data):
    path = os.path.join(work, name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def run(name, scene_path, want_exit, want_error=None):
    out = os.path.join(work, "out.bmp")
    if os.path.exists(out):
        os.remove(out)
    result = subprocess.run([raycast, "--quiet", scene_path, out], capture_output=True, timeout=20)
    stderr = result.stderr.decode("utf-8", "replace")
    if result.returncode != want_exit:
        failures.append(f"{name}: exit {result.returncode}, expected {want_exit}: {stderr.strip()}")
    elif want_error is not None and not stderr.startswith(want_error):
        failures.append(f"{name}: stderr {stderr.strip()!r}, expected it to start with {want_error!r}")
    elif want_exit == 0 and not os.path.exists(out):
        failures.append(f"{name}: no image written")
    else:
        print(f"ok: {name} -> exit {result.returncode} {stderr.strip()}")


write("tri.obj", TRIANGLE)
write("bom.obj", BOM + TRIANGLE)
# Line 2, column 5: the BOM before line 1 must not shift a column of line 1 either (see below).
write("bom_bad.obj", BOM + b"v 0 0 0\nv 1 zero 0\n")
write("bom_bad1.obj", BOM + b"v 0 zero 0\n")

run("scene with a BOM", write("bom.txt", BOM + scene(b"tri.obj")), 0)
# 'centre' is an unknown field at line 1, column 21 when the mark is not counted.
bad_camera = CAMERA.replace(b"center", b"centre")
path = write("bom_bad.txt", BOM + scene(b"tri.obj", camera=bad_camera))
run("scene with a BOM, error on line 1", path, 3, f"{path}:1:21: error: unknown field 'centre'")
run("OBJ with a BOM", write("bom_obj.txt", scene(b"bom.obj")), 0)
run("OBJ with a BOM, error on line 1", write("bom_obj_bad1.txt", scene(b"bom_bad1.obj")), 3,
    os.path.join(work, "bom_bad1.obj") + ":1:5: error: expected a finite vertex coordinate")
run("OBJ with a BOM, error on line 2", write("bom_obj_bad.txt", scene(b"bom_bad.obj")), 3,
    os.path.join(work, "bom_bad.obj") + ":2:5: error: expected a finite vertex coordinate")

# Line ends: the scene's error is at line 5, column 25 (a missing mesh), the OBJ's at line 4, column 7.
for end_name, end in (("LF", b"\n"), ("CR", b"\r"), ("CRLF", b"\r\n")):
    path = write(f"ends_{end_name}.txt", scene(b"missing.obj").replace(b"\n", end))
    run(f"scene with {end_name} line ends", path, 4, f"{path}:5:25: error: cannot find mesh 'missing.obj'")
    obj = write(f"ends_{end_name}.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".replace(b"\n", end))
    run(f"OBJ with {end_name} line ends", write(f"ends_obj_{end_name}.txt", scene(os.path.basename(obj).encode())),
        3, f"{obj}:4:7: error: face vertex index 9 out of range")

# Control bytes in the obj_file path: tri.obj exists, so a path cut at the NUL would load it.
for byte, shown in ((b"\x00", "\\x00"), (b"\x01", "\\x01"), (b"\x7f", "\\x7f")):
    path = write("control.txt", scene(b"tri.obj" + byte + b"x"))
    run(f"obj_file path with byte {shown}", path, 3,
        f"{path}:5:25: error: file name 'tri.obj{shown}x' holds control byte '{shown}' at character 8")


def render(name, direction):
    """Exit status, stderr and image bytes of a sphere scene seen along `direction` (line 3)."""
    text = (b"PerspectiveCamera {\ncenter 0 0 0\ndirection " + direction + b"\nup 0 1 0\nangle 60 width 16 height 12 }\n"
            b"Lights { numLights 1 DirectionalLight { direction " + direction + b" color 1 1 1 } }\n"
            b"Materials { numMaterials 1 Material { diffuseColor 1 0 0 } }\n"
            b"Group { numObjects 2 MaterialIndex 0 Sphere { center 3 3 -3 radius 2 }\n"
            b"Sphere { center 3 0 0 radius 1 } }\n")
    path = write(name + ".txt", text)
    out = os.path.join(work, name + ".bmp")
    result = subprocess.run([raycast, "--quiet", path, out], capture_output=True, timeout=20)
    image = open(out, "rb").read() if os.path.exists(out) else None
    return result.returncode, result.stderr.decode("utf-8", "replace").strip(), path, image


for scaled, plain in ((b"1e308 1e308 -1e308", b"1 1 -1"), (b"1e-320 0 0", b"1 0 0")):
    code, stderr, path, image = render("scaled", scaled)
    plain_code, plain_stderr, _, plain_image = render("plain", plain)
    name = f"direction {scaled.decode()}"
    if plain_code != 0:
        failures.append(f"{name}: the plain scene failed: {plain_stderr}")
    elif code == 0 and image == plain_image:
        print(f"ok: {name} renders as {plain.decode()}")
    elif code == 3 and stderr.startswith(f"{path}:3:11: error: ") and "finite" not in stderr:
        print(f"ok: {name} refused at the direction: {stderr}")  # a denormal read as zero
    elif code == 3 and "expected a finite number" in stderr:
        print(f"skipped: {name} is not finite in this build's Real: {stderr}")
    else:
        failures.append(f"{name}: exit {code}, {'another image' if code == 0 else stderr}")

shutil.rmtree(work, ignore_errors=True)
for failure in failures:
    print("FAILED:", failure)
sys.exit(1 if failures else 0)
