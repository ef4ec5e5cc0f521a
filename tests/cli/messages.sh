#!/usr/bin/env bash
# Command-line mistakes get a message that names the fix (README, "Usage").
# Usage: messages.sh RAYCAST TESTCASES
set -u
raycast=$1
testcases=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene=$testcases/scene01_basic.txt
status=0
# expect CODE TEXT -- ARGS: exit CODE and TEXT in stdout or stderr.
expect() {
    local code=$1 text=$2; shift 3
    local output got
    output=$(cd "$work" && "$raycast" "$@" 2>&1); got=$?
    if [ "$got" -ne "$code" ] || [[ "$output" != *"$text"* ]]; then
        echo "FAIL: raycast $* -> exit $got, expected $code with '$text':"; echo "$output" | head -5; status=1
    else
        echo "ok: raycast $*"
    fi
}
expect 2 "unknown option '--thread' (did you mean '--threads'?)" -- --thread 2 "$scene" out.bmp
expect 2 "unknown option '--tol' for diff (did you mean '--tolerance'?)" -- diff --tol 3 a.bmp b.bmp
expect 2 "unknown command 'dif' (did you mean 'diff'?)" -- dif a.bmp b.bmp
expect 2 "unknown command 'merg' (did you mean 'merge'?)" -- merg out.bmp 0.tile 1.tile
expect 0 "usage: raycast diff" -- diff a.bmp --help
expect 0 "usage: raycast merge" -- merge -h
expect 0 "--threads N" -- "$scene" out.bmp --help
expect 0 "raycast 1." -- "$scene" --version
expect 2 "raycast --size 100 50 --depth d.bmp 9 10 --normals n.bmp s.txt o.bmp" -- \
    -input s.txt -size 100 50 -output o.bmp -depth 9 10 d.bmp -normals n.bmp
expect 2 "--depth FILE [NEAR FAR]: FAR is missing after '5'" -- --depth d.bmp 5 "$scene" out.bmp
expect 2 "option --size needs W H" -- "$scene" out.bmp --size 10
# A value meant as a number but not a finite one is refused by name, not
# taken for a missing value or an operand.
expect 2 "--depth takes finite numbers, not 'nan'" -- --depth d.bmp 5 nan "$scene" out.bmp
expect 2 "--depth takes finite numbers, not 'inf'" -- --depth d.bmp inf 10 "$scene" out.bmp
# A value is shown as an input word is: control bytes escaped.
expect 2 "--accel takes auto, bvh, lbvh, screen or none, not '\x1b]0;t\x07'" -- --accel $'\e]0;t\a' "$scene" out.bmp
# A tile file has no image format; numbers beyond a range say the range.
expect 2 "--tile writes a tile file, which has no image format" -- --tile 0/2 --format png "$scene" out.bmp
expect 2 "--tile takes K/N, whole numbers with 0 <= K < N (N at most the image's rows), not '0/2147483648'" -- \
    --tile 0/2147483648 "$scene" out.bmp
expect 2 "--seed takes a whole number from 0 to 18446744073709551615, not '18446744073709551616'" -- \
    --seed 18446744073709551616 "$scene" out.bmp
expect 2 "merge needs OUT (.bmp, .png, .ppm or -) and at least one tile" -- merge out.png
# An output option given twice would leave its first file unwritten.
expect 2 "--depth given twice ('a.bmp' and 'b.bmp'): each writes one file; give it once" -- \
    --depth a.bmp --depth b.bmp "$scene" out.bmp
expect 2 "--normals given twice" -- --normals a.bmp "$scene" out.bmp --normals b.bmp
expect 2 "--samples-map given twice" -- --adaptive --samples-map a.bmp --samples-map b.bmp "$scene" out.bmp
expect 2 "--spp cannot be combined with --adaptive, which places its own jittered samples" -- \
    --spp 4 --adaptive "$scene" out.bmp
# explain's X and Y: a negative one is outside the image, not an option.
expect 2 "pixel (-1, 5) is outside the" -- explain "$scene" -1 5
expect 2 "too many arguments: explain takes SCENE.txt X Y" -- explain "$scene" 1 2 3
[ ! -e "$work/out.bmp" ] || { echo "FAIL: a refused command wrote out.bmp"; status=1; }
# A number too small for a double is 0, as strtod has it (1e400 is refused).
expect 0 "" -- --quiet --adaptive --threshold 1e-400 "$scene" tiny.bmp
expect 2 "--threshold takes a number of levels from 0 to 255, not '1e400'" -- --adaptive --threshold 1e400 "$scene" x.bmp
# --seed takes a leading + as the other whole numbers do (--tile +1/+4).
(cd "$work" && "$raycast" --quiet --spp 3 --seed +7 "$scene" plus.bmp && "$raycast" --quiet --spp 3 --seed 7 "$scene" seven.bmp) \
    && cmp -s "$work/plus.bmp" "$work/seven.bmp" && echo "ok: --seed +7 is --seed 7" \
    || { echo "FAIL: --seed +7 is not --seed 7"; status=1; }
# --stats prints its figures with --quiet too (--quiet silences warnings only).
stats=$(cd "$work" && "$raycast" --quiet --stats "$testcases/scene08_triangles.txt" out.bmp 2>&1)
if [[ "$stats" != *"rays: "* ]] || [[ "$stats" == *warning* ]]; then
    echo "FAIL: --quiet --stats: $stats"; status=1
else
    echo "ok: --quiet --stats prints the figures and no warning"
fi
# --depth's default range: a ground plane to the horizon does not stretch it
# (the sphere's hits, t 9..10, set it), and --stats says what it is.
depth_scene() {
    printf 'PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 40 width 64 height 64 }\n'
    printf 'Lights { numLights 1 DirectionalLight { direction 0 -1 -1 color 1 1 1 } }\n'
    printf 'Materials { numMaterials 1 Material { diffuseColor 1 1 1 } }\n'
    printf 'Group { numObjects %s MaterialIndex 0 Plane { normal 0 1 0 offset -1 } %s }\n' "$1" "$2"
}
depth_scene 2 'Sphere { center 0 0 0 radius 1 }' > "$work/depth.txt"
depth_scene 1 '' > "$work/plane.txt"
range() { (cd "$work" && "$raycast" --quiet --stats --depth d.bmp "$1" o.bmp 2>&1) | awk -v k="$2" '$1 == k":" { print $2 }'; }
far=$(range depth.txt depth_far); near=$(range depth.txt depth_near); plane_far=$(range plane.txt depth_far)
if awk -v n="$near" -v f="$far" -v p="$plane_far" 'BEGIN { exit !(n > 8.9 && f < 10.1 && p > 50) }'; then
    echo "ok: default --depth range $near..$far beside a plane (plane alone: ..$plane_far)"
else
    echo "FAIL: default --depth range near=$near far=$far, plane alone far=$plane_far"; status=1
fi
exit $status
