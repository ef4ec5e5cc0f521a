#!/usr/bin/env bash
# A mesh file named by many TriangleMesh blocks is loaded and accelerated once.
# - 10,000 blocks naming one 20,000-triangle grid, each under its own
#   Translate, render under a 200 MB address-space limit (ulimit -v): one copy
#   of the mesh and its BVH takes about 1 MB, ten thousand copies about 11 GB;
#   --stats counts the triangles once per block and BVH nodes of one mesh tree
#   plus the top-level tree over the 10,000 instances.
# - The grid named twice with two MaterialIndex values: each instance shows its
#   own material, and the image is the one of two separate copies of the file.
# Usage: shared_mesh.sh RAYCAST WORKDIR
set -u
raycast=$1
work=$2
rm -rf "$work" && mkdir -p "$work"
trap 'rm -rf "$work"' EXIT
status=0
fail() { echo "FAIL: $*"; status=1; }
limit_kb=200000

python3 - "$work" <<'PY'
import sys
work = sys.argv[1]
n = 100  # 100 x 100 quads of two triangles: 20,000 triangles
with open(f"{work}/grid.obj", "w") as f:
    for j in range(n + 1):
        for i in range(n + 1):
            f.write(f"v {i / n} {j / n} {((i * 7 + j * 13) % 10) / 1000}\n")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            f.write(f"f {a} {a + 1} {a + n + 2}\nf {a} {a + n + 2} {a + n + 1}\n")
head = ("Lights { numLights 1 DirectionalLight { direction 0.2 0.3 -1 color 1 1 1 } }\n"
        "Materials { numMaterials 2 Material { diffuseColor 1 0 0 } Material { diffuseColor 0 1 0 } }\n")
def instance(material, x, y, file):
    return f"MaterialIndex {material}\nTransform {{ Translate {x} {y} 0 TriangleMesh {{ obj_file {file} }} }}\n"
k = 100  # 100 x 100 instances, a checkerboard of the two materials
with open(f"{work}/many.txt", "w") as f:
    f.write("PerspectiveCamera { center 0 0 200 direction 0 0 -1 up 0 1 0 angle 40 width 64 height 64 }\n" + head)
    f.write(f"Group {{ numObjects {k * k}\n")
    for j in range(k):
        for i in range(k):
            f.write(instance((i + j) % 2, i * 1.25 - 62.5, j * 1.25 - 62.5, "grid.obj"))
    f.write("}\n")
with open(f"{work}/one.txt", "w") as f:
    f.write("PerspectiveCamera { center 0 0 200 direction 0 0 -1 up 0 1 0 angle 40 width 64 height 64 }\n" + head)
    f.write("Group { numObjects 1\n" + instance(0, 0, 0, "grid.obj") + "}\n")
# Left red, right green; the same with a second file for the right one.
for name, second in (("two", "grid.obj"), ("two_copies", "copy.obj")):
    with open(f"{work}/{name}.txt", "w") as f:
        f.write("PerspectiveCamera { center 0 0 5 direction 0 0 -1 up 0 1 0 angle 40 width 32 height 32 }\n" + head)
        f.write("Group { numObjects 2\n" + instance(0, -1.1, -0.5, "grid.obj") + instance(1, 0.1, -0.5, second) + "}\n")
PY
cp "$work/grid.obj" "$work/copy.obj"

# stats_of NAME KEY: the value of KEY in NAME's --stats output
stats_of() { awk -v key="$2:" '$1 == key { print $2 }' "$work/$1.err"; }

bash -c "ulimit -v $limit_kb && exec \"\$0\" --threads 2 --stats \"\$1\" \"\$2\"" "$raycast" "$work/many.txt" \
    "$work/many.bmp" 2> "$work/many.err"
code=$?
if [ $code -ne 0 ]; then
    fail "10,000 references under ulimit -v $limit_kb: exit $code: $(head -c 300 "$work/many.err")"
else
    [ "$(wc -c < "$work/many.bmp")" = $((54 + 64 * 64 * 3)) ] || fail "many.bmp is not a 64x64 image"
    "$raycast" --threads 2 --stats "$work/one.txt" "$work/one.bmp" 2> "$work/one.err" || fail "one.txt: exit $?"
    [ "$(stats_of many triangles)" = 200000000 ] || fail "triangles $(stats_of many triangles), expected 10,000 x 20,000"
    # One mesh tree and a top-level tree over 10,000 instances (at most 2 x 10,000 - 1 nodes).
    mesh_nodes=$(stats_of one bvh_nodes)
    [ "$(stats_of many bvh_nodes)" -le $((mesh_nodes + 2 * 10000)) ] ||
        fail "bvh_nodes $(stats_of many bvh_nodes): more than one tree of $mesh_nodes nodes and the top-level tree"
fi

for name in two two_copies; do
    "$raycast" --threads 2 "$work/$name.txt" "$work/$name.bmp" 2> "$work/$name.err" ||
        fail "$name.txt: exit $?: $(cat "$work/$name.err")"
done
cmp -s "$work/two.bmp" "$work/two_copies.bmp" || fail "the grid named twice renders unlike two copies of it"
# Row 16 (from the bottom) through both instances: left red, middle background, right green.
python3 - "$work/two.bmp" <<'PY' || status=1
import sys
data = open(sys.argv[1], "rb").read()
def pixel(x, y):  # 32 wide, 24-bit BGR rows of 96 bytes, bottom row first
    b, g, r = data[54 + y * 96 + 3 * x: 54 + y * 96 + 3 * x + 3]
    return r, g, b
left, middle, right, corner = pixel(8, 16), pixel(16, 16), pixel(24, 16), pixel(0, 0)
checks = [(left[0] > 0 and left[1] == 0 and left[2] == 0, f"left instance not red: {left}"),
          (right[1] > 0 and right[0] == 0 and right[2] == 0, f"right instance not green: {right}"),
          (middle == corner, f"the gap {middle} is not the background {corner}")]
for ok, message in checks:
    if not ok:
        print("FAIL: " + message)
sys.exit(0 if all(ok for ok, _ in checks) else 1)
PY
exit $status
