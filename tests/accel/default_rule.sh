#!/usr/bin/env bash
# The rule by which --accel auto picks what serves a mesh (README, --accel):
# screen bins for a uniform render, unless the faces' spans would cost more
# than kMostBinTestsPerPixel tests a pixel (a pile of layers); a tree with
# --adaptive, with --accel bvh or lbvh, and for such a pile. --accel screen
# bins every mesh, the pile too, and refuses --adaptive. Read from --stats
# (bin_entries, bvh_nodes); the images are --accel none's.
# Usage: default_rule.sh RAYCAST WORKDIR
source "$(dirname "$0")/../input/setup.sh"  # raycast, work, status, fail

python3 "$(dirname "$0")/make_grid.py" "$work/grid.obj" 40  # a few faces a pixel
python3 - "$work" <<'PY'
import sys
work = sys.argv[1]
layers = 100  # squares filling the view, one behind the other
with open(f"{work}/pile.obj", "w") as f:
    for k in range(layers):
        z = -k * 0.01
        f.write(f"v -5 -5 {z}\nv 5 -5 {z}\nv 5 5 {z}\nv -5 5 {z}\n")
        f.write(f"f {4 * k + 1} {4 * k + 2} {4 * k + 3}\nf {4 * k + 1} {4 * k + 3} {4 * k + 4}\n")
rest = ("Lights { numLights 1 DirectionalLight { direction 0.2 -0.5 -1 color 0.8 0.8 0.8 } }\n"
        "Background { color 0.1 0.1 0.2 }\n"
        "Materials { numMaterials 1 PhongMaterial { diffuseColor 0.7 0.6 0.5 } }\n")
# A closed sphere of 60 x 30 quads: from its centre a ring of faces lies
# astride the camera plane, reaching (by their regions) few blocks if any.
rings, segments = 30, 60
with open(f"{work}/ball.obj", "w") as f:
    import math
    f.write("v 0 1 0\nv 0 -1 0\n")
    for i in range(1, rings):
        for j in range(segments):
            t, p = math.pi * i / rings, 2 * math.pi * j / segments
            f.write(f"v {math.sin(t) * math.cos(p):.6f} {math.cos(t):.6f} {math.sin(t) * math.sin(p):.6f}\n")
    at = lambda i, j: 3 + (i - 1) * segments + j % segments
    for j in range(segments):
        f.write(f"f 1 {at(1, j + 1)} {at(1, j)}\nf 2 {at(rings - 1, j)} {at(rings - 1, j + 1)}\n")
    for i in range(1, rings - 1):
        for j in range(segments):
            f.write(f"f {at(i, j)} {at(i, j + 1)} {at(i + 1, j + 1)}\nf {at(i, j)} {at(i + 1, j + 1)} {at(i + 1, j)}\n")
with open(f"{work}/ball.txt", "w") as f:
    f.write("PerspectiveCamera { center 0.05 0.02 0 direction 0.3 0.1 -1 up 0 1 0 angle 70 width 256 height 192 }\n" +
            rest + "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file ball.obj } }\n")
# 3,000 floors under the camera, each astride its plane and covering the
# lower half of the view: far more than 64 tests a pixel, so a tree.
with open(f"{work}/floors.obj", "w") as f:
    for k in range(3000):
        y = -1 - k * 0.001
        f.write(f"v -100 {y} -100\nv 100 {y} -100\nv 0 {y} 100\nf {3 * k + 1} {3 * k + 3} {3 * k + 2}\n")
with open(f"{work}/floors.txt", "w") as f:
    f.write("PerspectiveCamera { center 0 0 0 direction 0 -0.2 -1 up 0 1 0 angle 60 width 64 height 48 }\n" + rest +
            "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file floors.obj } }\n")
with open(f"{work}/grid.txt", "w") as f:
    f.write("PerspectiveCamera { center 0 2 2.5 direction 0 -0.6 -1 up 0 1 0 angle 45 width 64 height 48 }\n" + rest +
            "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file grid.obj } }\n")
with open(f"{work}/pile.txt", "w") as f:
    f.write("PerspectiveCamera { center 0 0 1 direction 0 0 -1 up 0 1 0 angle 60 width 64 height 48 }\n" + rest +
            "Group { numObjects 1 MaterialIndex 0 TriangleMesh { obj_file pile.obj } }\n")
PY

# expect NAME BINS(yes|no) TREE(yes|no) SCENE ARGS...
expect() {
    local name=$1 bins=$2 tree=$3 scene=$4
    shift 4
    "$raycast" --quiet --stats "$@" "$scene" "$work/$name.bmp" 2> "$work/$name.err" || { fail "$name: the render"; return; }
    local entries nodes
    entries=$(sed -n 's/^bin_entries: //p' "$work/$name.err")
    nodes=$(sed -n 's/^bvh_nodes: //p' "$work/$name.err")
    echo "$name: bin_entries $entries, bvh_nodes $nodes"
    [[ $bins == yes ]] && ! ((entries > 0)) && fail "$name: no screen bins"
    [[ $bins == no ]] && ((entries != 0)) && fail "$name: screen bins ($entries entries)"
    [[ $tree == yes ]] && ! ((nodes > 1)) && fail "$name: no mesh tree"
    [[ $tree == no ]] && ((nodes > 1)) && fail "$name: a mesh tree ($nodes nodes)"
    "$raycast" --quiet --accel none "$@" "$scene" "$work/$name.none.bmp" || { fail "$name: --accel none"; return; }
    cmp -s "$work/$name.bmp" "$work/$name.none.bmp" || fail "$name: differs from --accel none"
}
expect grid_default yes no "$work/grid.txt"
expect grid_spp4 yes no "$work/grid.txt" --spp 4
expect grid_adaptive no yes "$work/grid.txt" --adaptive
expect grid_bvh no yes "$work/grid.txt" --accel bvh
expect grid_lbvh no yes "$work/grid.txt" --accel lbvh
expect pile_default no yes "$work/pile.txt"
# A camera inside a mesh: the faces astride its plane go to the blocks their
# regions may meet, not to every pixel, and the mesh keeps its bins.
expect ball_inside yes no "$work/ball.txt"
expect ball_inside_spp2 yes no "$work/ball.txt" --spp 2
expect floors_default no yes "$work/floors.txt"
expect floors_screen yes no "$work/floors.txt" --accel screen
expect pile_screen yes no "$work/pile.txt" --accel screen
expect grid_screen_spp3 yes no "$work/grid.txt" --accel screen --spp 3
# --accel screen bins a uniform render's samples: not --adaptive's.
"$raycast" --quiet --accel screen --adaptive "$work/grid.txt" "$work/refused.bmp" 2> "$work/refused.err"
code=$?
((code == 2)) || fail "--accel screen --adaptive: exit $code, not 2 (a usage error)"
grep -q -- "--adaptive" "$work/refused.err" || fail "--accel screen --adaptive: the message names no --adaptive"
[ -e "$work/refused.bmp" ] && fail "--accel screen --adaptive wrote an image"
exit $status
