#!/usr/bin/env bash
# The default --accel auto bins the meshes of a uniform render by the screen
# (src/accel/screen_bins.cpp) and must give the bytes of --accel none (every
# primitive for every ray), image, --depth and --normals alike:
# - every stability scene with a mesh: scales from 1e-100 to 1e100, offsets
#   to 1e7 (directly and under Transforms), a camera inside a cube, fields of
#   view of 0.01 and 179 degrees, grazing views, non-square and 1x1 images;
# - generated scenes: a camera among a soup of triangles (some astride or
#   behind the camera plane, slivers, sub-pixel ones, one spanning the
#   scene, faces repeated: ties), a fine grid seen edge-on (rays through shared edges), the same
#   mesh twice in the world and once under a rotation, beside a sphere and a
#   plane;
# - with --spp 4 (a grid of samples), --spp 3 (jitter: samples up to half a
#   pixel off), a --crop (with --depth, and alone), and a --tile band's rows.
# Usage: screen_same_bytes.sh RAYCAST WORKDIR
source "$(dirname "$0")/../input/setup.sh"  # raycast, work, status, fail
stability=$(cd "$(dirname "$0")/../stability/scenes" && pwd)

python3 - "$work" <<'PY'
import random, sys
work = sys.argv[1]
rng = random.Random(7)
vs, fs = [], []
def vertex(x, y, z):
    vs.append((x, y, z))
    return len(vs)
# Around the camera at the origin, looking down -z: triangles in front, astride
# the camera plane and behind it, slivers and tiny ones.
for k in range(1500):
    cx, cy, cz = rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-4, 1.5)
    size = rng.choice([1e-3, 0.01, 0.2, 1.0])
    a = vertex(cx, cy, cz)
    b = vertex(cx + size * rng.uniform(-1, 1), cy + size * rng.uniform(-1, 1), cz + size * rng.uniform(-1, 1))
    if k % 7 == 0:  # a sliver along the first edge
        c = vertex((vs[a - 1][0] + vs[b - 1][0]) / 2 + 1e-7, (vs[a - 1][1] + vs[b - 1][1]) / 2, (vs[a - 1][2] + vs[b - 1][2]) / 2)
    else:
        c = vertex(cx + size * rng.uniform(-1, 1), cy + size * rng.uniform(-1, 1), cz + size * rng.uniform(-1, 1))
    fs.append((a, b, c))
fs.append((vertex(-100, -2, -100), vertex(100, -2, -100), vertex(0, -2, 100)))
# Ties: faces repeated as they are and with their winding reversed (the
# first in the file wins each).
for k in range(0, 600, 10):
    a, b, c = fs[k]
    fs += [(a, b, c), (c, b, a)]
with open(f"{work}/soup.obj", "w") as f:
    f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vs)
    f.writelines(f"f {a} {b} {c}\n" for a, b, c in fs)
lights = ("Lights { numLights 2 DirectionalLight { direction 0.2 -0.5 -1 color 0.8 0.8 0.8 }\n"
          "PointLight { position 2 3 4 color 0.6 0.6 0.5 } }\nBackground { color 0.1 0.1 0.2 }\n")
materials = ("Materials { numMaterials 3 PhongMaterial { diffuseColor 0.7 0.6 0.5 specularColor 0.3 0.3 0.3 shininess 20 }\n"
             "PhongMaterial { diffuseColor 0.2 0.7 0.3 } PhongMaterial { diffuseColor 0.3 0.3 0.9 } }\n")
def scene(name, camera, group):
    with open(f"{work}/{name}.txt", "w") as f:
        f.write(camera + lights + materials + group)
scene("soup", "PerspectiveCamera { center 0 0 0 direction 0.05 0.02 -1 up 0 1 0 angle 100 width 96 height 80 }\n",
      "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file soup.obj } }\n")
scene("edge_on", "PerspectiveCamera { center -1.3 0.06 0.013 direction 1 -0.04 0.01 up 0 1 0 angle 50 width 90 height 60 }\n",
      "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file grid.obj } }\n")
scene("mixed", "PerspectiveCamera { center 0.4 1.2 3 direction -0.1 -0.4 -1 up 0 1 0 angle 45 width 80 height 64 }\n",
      "Group { numObjects 6 MaterialIndex 0 TriangleMesh { obj_file grid.obj }\n"
      "MaterialIndex 1 TriangleMesh { obj_file grid.obj }\n"
      "MaterialIndex 2 Transform { YRotate 30 Translate 0 0.3 0 TriangleMesh { obj_file grid.obj } }\n"
      "Sphere { center 0.3 0.2 0.4 radius 0.3 }\n"
      "Plane { normal 0 1 0 offset -0.5 }\n"
      "Transform { Scale 0.5 0.5 0.5 Translate -1 0.5 0 TriangleMesh { obj_file soup.obj } } }\n")
PY
python3 "$(dirname "$0")/make_grid.py" "$work/grid.obj" 60
[ -s "$work/soup.obj" ] && [ -s "$work/grid.obj" ] || { echo "FAIL: no generated meshes"; exit 1; }

# same NAME SCENE ARGS...: the default and --accel none write the same image,
# depth and normals (or, where a scene is beyond the build's range, as with
# a float build's 1e100, fail alike).
same() {
    local name=$1 scene=$2
    shift 2
    local dir code=()
    dir=$(dirname "$scene")
    for accel in auto none; do
        (cd "$dir" && "$raycast" --quiet --accel "$accel" --threads 2 "$@" --depth "$work/$name.$accel.depth.bmp" \
            --normals "$work/$name.$accel.normals.bmp" "$scene" "$work/$name.$accel.bmp" 2> "$work/$name.$accel.err")
        code+=($?)
    done
    if ((code[0] != 0 || code[1] != 0)); then
        ((code[0] == code[1])) && cmp -s "$work/$name.auto.err" "$work/$name.none.err" ||
            fail "$name: exit ${code[0]} for the default, ${code[1]} for --accel none"
        return
    fi
    for part in "" .depth .normals; do
        cmp -s "$work/$name.auto$part.bmp" "$work/$name.none$part.bmp" ||
            fail "$name: the default's${part:- image} differs from --accel none's"
    done
}

checked=0
for scene in "$stability"/*.txt "$work"/soup.txt "$work"/edge_on.txt "$work"/mixed.txt; do
    grep -q TriangleMesh "$scene" || continue
    name=$(basename "$scene" .txt)
    same "$name" "$scene"
    checked=$((checked + 1))
done
for scene in "$work"/soup.txt "$work"/mixed.txt "$stability"/translate_xform_1e7.txt "$stability"/cube_inside.txt; do
    name=$(basename "$scene" .txt)
    same "$name.spp4" "$scene" --spp 4
    same "$name.spp3" "$scene" --spp 3 --seed 5
    same "$name.crop" "$scene" --crop 7 5 41 39
done
# A crop alone: the bins cover just its rectangle (with --depth above, whose
# range comes from the whole frame, they cover the frame).
for accel in auto none; do
    "$raycast" --quiet --accel "$accel" --crop 9 3 60 50 "$work/soup.txt" "$work/soup.crop_only.$accel.bmp" ||
        fail "soup: --crop with --accel $accel"
done
cmp -s "$work/soup.crop_only.auto.bmp" "$work/soup.crop_only.none.bmp" ||
    fail "soup: the default's crop differs from --accel none's"
# A band of rows, as a --tile renders it (its region culls the trees, its rows the bins).
for accel in auto none; do
    "$raycast" --quiet --accel "$accel" --tile 2/3 "$work/soup.txt" "$work/soup.$accel.tile" ||
        fail "soup: --tile 2/3 with --accel $accel"
done
cmp -s "$work/soup.auto.tile" "$work/soup.none.tile" || fail "soup: the default's tile 2/3 differs from --accel none's"
echo "compared $checked scenes with meshes"
((checked >= 25)) || fail "only $checked scenes with meshes found"
exit $status
