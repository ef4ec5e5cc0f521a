"""Mesh provenance under nested Transforms: for pixels whose nearest object is
a TriangleMesh, the face explain names (its OBJ file:line and vertex numbers),
pushed through the printed chain of Transform matrices, contains the printed
world hit point, within rounding.

usage: explain_mesh.py RAYCAST SCENE"""
import json
import subprocess
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import report  # noqa: E402

WANTED_HITS = 8


def mat_vec(m, v):
    return [sum(m[r][c] * v[c] for c in range(4)) for r in range(4)]


def sub(a, b):
    return [a[k] - b[k] for k in range(3)]


def dot(a, b):
    return sum(a[k] * b[k] for k in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def obj_vertices_and_line(path, line_number):
    vertices = []
    with open(path) as f:
        lines = f.read().splitlines()
    for line in lines:
        words = line.split()
        if words and words[0] == "v":
            vertices.append([float(w) for w in words[1:4]])
    return vertices, lines[line_number - 1]


def barycentric(p, a, b, c):
    n = cross(sub(b, a), sub(c, a))
    area = dot(n, n)
    u = dot(cross(sub(c, b), sub(p, b)), n) / area
    v = dot(cross(sub(a, c), sub(p, c)), n) / area
    return u, v, 1 - u - v, dot(sub(p, a), n) / area ** 0.5


def check(hit_object, hit, failures, where):
    mesh = hit_object["mesh"]
    vertices, face_line = obj_vertices_and_line(mesh["path"], mesh["face_line"])
    corners = [int(w.split("/")[0]) for w in face_line.split()[1:]]
    if face_line.split()[0] != "f" or not set(mesh["face_vertices"]) <= set(corners):
        failures.append("%s: line %d %r is not a face of %s" % (where, mesh["face_line"], face_line,
                                                                mesh["face_vertices"]))
        return
    world = []
    for number in mesh["face_vertices"]:
        p = vertices[number - 1] + [1.0]
        for step in reversed(hit_object["path"]):
            if "object_to_world" in step:
                p = mat_vec(step["object_to_world"], p)
        world.append(p[:3])
    u, v, w, off_plane = barycentric(hit["point"], *world)
    rounding = 1e-6 if all(abs(c) < 1e3 for c in hit["point"]) else 1e-3
    if min(u, v, w) < -rounding or abs(off_plane) > rounding:
        failures.append("%s: hit %s is not on face %s (barycentric %g %g %g, off the plane by %g)" %
                        (where, hit["point"], world, u, v, w, off_plane))


def main():
    raycast, scene = sys.argv[1:3]
    failures, found = [], 0
    # Nearest the image centre first, where the mesh is.
    grid = sorted(((x, y) for y in range(0, 48, 3) for x in range(0, 64, 3)),
                  key=lambda p: (p[0] - 36) ** 2 + (p[1] - 26) ** 2)
    for x, y in grid:
        out = subprocess.run([raycast, "explain", scene, str(x), str(y), "--json"], capture_output=True,
                             text=True, check=True).stdout
        sample = json.loads(out)["samples"][0]
        nearest = [o for o in sample["objects"] if o["nearest"]]
        if not nearest or nearest[0]["kind"] != "TriangleMesh":
            continue
        transforms = sum(1 for step in nearest[0]["path"] if step["kind"] == "Transform")
        if transforms != 3:
            failures.append("(%d, %d): the mesh is under %d Transforms, the scene says 3" % (x, y, transforms))
        check(nearest[0], sample["hit"], failures, "(%d, %d)" % (x, y))
        found += 1
        if found == WANTED_HITS:
            break
    if found < WANTED_HITS:
        failures.append("only %d pixels hit the mesh" % found)
    return report(failures, "%d mesh hits checked" % found)


if __name__ == "__main__":
    sys.exit(main())
