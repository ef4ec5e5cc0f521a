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
[ ! -e "$work/out.bmp" ] || { echo "FAIL: a refused command wrote out.bmp"; status=1; }
# --stats prints its figures with --quiet too (--quiet silences warnings only).
stats=$(cd "$work" && "$raycast" --quiet --stats "$testcases/scene08_triangles.txt" out.bmp 2>&1)
if [[ "$stats" != *"rays: "* ]] || [[ "$stats" == *warning* ]]; then
    echo "FAIL: --quiet --stats: $stats"; status=1
else
    echo "ok: --quiet --stats prints the figures and no warning"
fi
exit $status
