#!/usr/bin/env bash
# Inputs that are not regular files - a FIFO, /dev/zero, /dev/urandom, a
# socket, a folder - are refused at once with "not a regular file" and the
# path, never waited on or read: as the scene (exit 4 with the usage), as an
# obj_file (exit 3 at its position), as a tile to merge (exit 4) and as an
# image to diff (exit 2). Every run is bounded by `timeout 10`, so that a
# reader that waits fails the test instead of hanging it.
# Usage: special_inputs.sh RAYCAST WORKDIR
source "$(dirname "$0")/setup.sh"

mkfifo "$work/fifo" || { echo "skipped: mkfifo failed"; exit 77; }
python3 -c 'import socket,sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' "$work/socket" ||
    fail "could not create a socket"
mkdir "$work/folder"

# A scene whose one TriangleMesh names $1 (line 5, column 25).
mesh_scene() {
    printf '%s\n' 'PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 4 height 4 }' \
        'Materials { numMaterials 1 Material { } }' \
        'Group { numObjects 1' \
        'MaterialIndex 0' \
        "TriangleMesh { obj_file $1 }" '}'
}

# run WANT_EXIT WANT_FIRST_LINE ARGS...: exit status and first stderr line.
run() {
    local want_exit=$1 want_line=$2
    shift 2
    timeout 10 "$raycast" "$@" >"$work/stdout" 2>"$work/stderr" </dev/null
    local code=$?
    local first
    first=$(head -n 1 "$work/stderr")
    if [ "$code" -eq 124 ]; then
        fail "$* hung (killed after 10 s)"
    elif [ "$code" -ne "$want_exit" ]; then
        fail "$*: exit $code, expected $want_exit ($first)"
    elif [ "$first" != "$want_line" ]; then
        fail "$*: stderr '$first', expected '$want_line'"
    else
        echo "ok: $* -> exit $code: $first"
    fi
}

for special in fifo socket folder /dev/zero /dev/urandom; do
    case $special in
        fifo) path=$work/fifo; kind="a FIFO" ;;
        socket) path=$work/socket; kind="a socket" ;;
        folder) path=$work/folder; kind="a folder" ;;
        *) path=$special; kind="a character device" ;;
    esac
    [ -e "$path" ] || { echo "skipped: $path does not exist"; continue; }
    reason="not a regular file ($kind)"
    # The scene.
    run 4 "raycast: error: cannot read '$path': $reason" "$path" "$work/out.bmp"
    if ! tail -n +2 "$work/stderr" | grep -q '^usage: raycast '; then fail "scene $path: no usage after the message"; fi
    # An obj_file.
    mesh_scene "$path" >"$work/mesh.txt"
    run 4 "$work/mesh.txt:5:25: error: cannot read '$path': $reason" "$work/mesh.txt" "$work/out.bmp"
    # A tile to merge, and an image to diff (first or second).
    run 4 "raycast: error: cannot read '$path': $reason" merge "$work/merged.bmp" "$path"
    run 2 "raycast diff: error: cannot read '$path': $reason" diff "$path" "$path"
    [ -e "$work/out.bmp" ] && fail "an image was written for $path"
    [ -e "$work/merged.bmp" ] && fail "a merged image was written for $path"
done
exit $status
