#!/usr/bin/env bash
# Files far larger than what they hold are refused after reading little of
# them, in little memory, with their position and without echoing them:
# a scene whose first word is 1.5 GB (a sparse file of NUL bytes) or 50 MB
# of letters, an OBJ of 1.5 GB of NUL bytes (no line end at all), an OBJ with
# a 10 MB word; shorter long words are echoed cut to 80 characters. Each run
# has a 200 MB address-space limit (a whole-file read fails it) and
# `timeout 10`; its peak memory is checked when /usr/bin/time is there.
# With a third argument `sanitized`, neither memory check is made (a
# sanitizer's shadow memory needs the address space and the resident pages).
# Usage: big_inputs.sh RAYCAST WORKDIR [sanitized]
source "$(dirname "$0")/setup.sh"
sanitized=${3:-}
address_limit_kb=200000
[ "$sanitized" = sanitized ] && address_limit_kb=unlimited
peak_limit_kb=65536

# run NAME WANT_EXIT WANT_STDERR_PREFIX MAX_STDERR_BYTES ARGS...
run() {
    local name=$1 want_exit=$2 want=$3 max_bytes=$4
    shift 4
    local timer=()
    [ -x /usr/bin/time ] && [ "$sanitized" != sanitized ] && timer=(/usr/bin/time -f %M -o "$work/peak_kb")
    (ulimit -v "$address_limit_kb" && exec timeout 10 "${timer[@]}" "$raycast" "$@") >/dev/null 2>"$work/stderr" </dev/null
    local code=$?
    local bytes
    bytes=$(wc -c <"$work/stderr")
    local first
    first=$(head -c 300 "$work/stderr" | head -n 1)
    if [ "$code" -ne "$want_exit" ]; then
        fail "$name: exit $code, expected $want_exit: $first"
    elif [ "${first#"$want"}" = "$first" ]; then
        fail "$name: stderr starts '$first', expected '$want'"
    elif [ "$bytes" -gt "$max_bytes" ]; then
        fail "$name: $bytes bytes of stderr (at most $max_bytes)"
    else
        local peak=""
        if [ -s "$work/peak_kb" ]; then
            peak=$(tail -n 1 "$work/peak_kb")
            [ "$peak" -gt "$peak_limit_kb" ] && fail "$name: peak memory $peak KB (at most $peak_limit_kb)"
            peak=", peak $peak KB"
        fi
        echo "ok: $name -> exit $code, $bytes bytes of stderr$peak: $first"
    fi
    rm -f "$work/peak_kb"
}

scene_head='PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 4 height 4 }
Materials { numMaterials 1 Material { } }'

# A scene whose first word is 1.5 GB of NUL bytes (sparse: no disk used), and one of 50 MB of letters.
truncate -s 1500M "$work/nul_scene.txt"
run "1.5 GB first word" 3 "$work/nul_scene.txt:1:1: error: word of more than 4096 characters" 200 \
    "$work/nul_scene.txt" "$work/out.bmp"
head -c 50000000 /dev/zero | tr '\0' a >"$work/letters.txt"
run "50 MB first word" 3 "$work/letters.txt:1:1: error: word of more than 4096 characters" 200 \
    "$work/letters.txt" "$work/out.bmp"
rm -f "$work/nul_scene.txt" "$work/letters.txt"

# A scene whose mesh is $1 (line 5, column 25).
mesh_scene() {
    printf '%s\n' "$scene_head" 'Group { numObjects 1' 'MaterialIndex 0' "TriangleMesh { obj_file $1 }" '}' \
        >"$work/mesh.txt"
}

truncate -s 1500M "$work/nul.obj"
mesh_scene "$work/nul.obj"
run "1.5 GB OBJ of NUL bytes" 3 "$work/nul.obj:1:1: error: line of more than 1048576 characters" 300 \
    "$work/mesh.txt" "$work/out.bmp"
rm -f "$work/nul.obj"

{ printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 2 '; head -c 10000000 /dev/zero | tr '\0' x; printf '\nf 1 2 3\n'; } \
    >"$work/word.obj"
mesh_scene "$work/word.obj"
run "10 MB word in an OBJ" 3 "$work/word.obj:4:1: error: line of more than 1048576 characters" 300 \
    "$work/mesh.txt" "$work/out.bmp"

# Shorter long words: shown cut to 80 characters, with their length.
long=$(head -c 100000 /dev/zero | tr '\0' y)
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 2 %s\nf 1 2 3\n' "$long" >"$work/word.obj"
run "100 kB word in an OBJ" 3 \
    "$work/word.obj:4:7: error: expected a finite vertex coordinate, found '${long:0:80}...' (100000 characters)" 300 \
    "$work/mesh.txt" "$work/out.bmp"
printf '%s\n%s { }\n' "$scene_head" "${long:0:4000}" >"$work/long_block.txt"
run "4000-character block name" 3 \
    "$work/long_block.txt:3:1: error: unknown top-level block '${long:0:80}...' (4000 characters)" 300 \
    "$work/long_block.txt" "$work/out.bmp"

[ -e "$work/out.bmp" ] && fail "an image was written"
exit $status
