#!/usr/bin/env bash
# --accel lbvh (mesh trees by the Morton build) gives the bytes of --accel none
# (every primitive for every ray) on a generated mesh made to stress the
# build: a bumpy sphere of 7,200 triangles, 1,500 copies of one triangle (one
# Morton code: the equal-code median splits), slivers, and a triangle that
# spans the scene; framed directly (the frustum-culled tree) and under a
# Transform (the whole tree), with one and with four samples per pixel.
# Usage: lbvh_same_bytes.sh RAYCAST WORKDIR
source "$(dirname "$0")/../input/setup.sh"  # raycast, work, status, fail

python3 - "$work" <<'PY'
import math, sys
work = sys.argv[1]
vs, fs = [], []
def vertex(x, y, z):
    vs.append((x, y, z))
    return len(vs)
rings, segments = 60, 60
for i in range(rings + 1):
    for j in range(segments):
        t, p = math.pi * i / rings, 2 * math.pi * j / segments
        r = 1 + 0.05 * math.sin(7 * t) * math.cos(5 * p)
        vertex(r * math.sin(t) * math.cos(p), r * math.cos(t), r * math.sin(t) * math.sin(p))
for i in range(rings):
    for j in range(segments):
        a, b = i * segments + j + 1, i * segments + (j + 1) % segments + 1
        fs += [(a, b, a + segments), (b, b + segments, a + segments)]
a, b, c = vertex(0.2, 0.2, 1.2), vertex(0.4, 0.25, 1.2), vertex(0.3, 0.4, 1.25)
fs += [(a, b, c)] * 1500
for k in range(200):
    x = -1.5 + 3 * k / 200
    fs.append((vertex(x, -1.2, 0.9), vertex(x + 1e-4, 1.2, 0.9), vertex(x + 2e-4, 0, 0.95)))
fs.append((vertex(-50, -1.3, -50), vertex(50, -1.3, -50), vertex(0, -1.3, 50)))
with open(f"{work}/stress.obj", "w") as f:
    f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vs)
    f.writelines(f"f {a} {b} {c}\n" for a, b, c in fs)
head = ("PerspectiveCamera { center 0.3 0.8 4 direction -0.05 -0.2 -1 up 0 1 0 angle 40 width 96 height 72 }\n"
        "Lights { numLights 2 DirectionalLight { direction 0.2 -0.5 -1 color 0.8 0.8 0.8 }\n"
        "PointLight { position 2 3 4 color 0.6 0.6 0.5 } }\n"
        "Background { color 0.1 0.1 0.2 }\n"
        "Materials { numMaterials 1 PhongMaterial { diffuseColor 0.7 0.6 0.5 specularColor 0.3 0.3 0.3 shininess 20 } }\n")
with open(f"{work}/direct.txt", "w") as f:
    f.write(head + "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file stress.obj } }\n")
with open(f"{work}/transformed.txt", "w") as f:
    f.write(head + "Group { numObjects 1 MaterialIndex 0 Transform { YRotate 20 Scale 1 1.1 1 "
            "TriangleMesh { obj_file stress.obj } } }\n")
PY
[ -s "$work/stress.obj" ] || { echo "FAIL: no generated mesh"; exit 1; }

same() {  # same NAME SCENE ARGS...: --accel lbvh and --accel none give the same file
    local name=$1 scene=$2
    shift 2
    "$raycast" --quiet --accel lbvh --threads 2 "$@" "$scene" "$work/$name.lbvh.bmp" || { fail "$name: lbvh run"; return; }
    "$raycast" --quiet --accel none --threads 2 "$@" "$scene" "$work/$name.none.bmp" || { fail "$name: none run"; return; }
    cmp -s "$work/$name.lbvh.bmp" "$work/$name.none.bmp" || fail "$name: --accel lbvh differs from --accel none"
}
same direct "$work/direct.txt"
same direct_spp4 "$work/direct.txt" --spp 4 --seed 2
same transformed "$work/transformed.txt"
exit $status
