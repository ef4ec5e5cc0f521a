#!/usr/bin/env bash
# Every path a run writes is checked (README, "Where the outputs go"): no
# output may be an input or another output, all outputs commit together,
# special files are written into or refused, never replaced, and signals or
# failed writes leave nothing behind. Usage: paths.sh RAYCAST TESTCASES CASE
# Exit 0 pass, 1 fail, 77 skipped (needs root or a tool).
set -u
raycast=$1
testcases=$2
case=$3
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'chattr -i "$work"/* 2>/dev/null; rm -rf "$work"' EXIT
cd "$work" || exit 1
cp "$testcases/scene01_basic.txt" scene.txt
mkdir mesh && cp "$testcases/mesh/bunny_1k.obj" mesh/
sed -e 's|obj_file [^ }]*|obj_file mesh/bunny_1k.obj|' "$testcases/scene06_bunny_1k.txt" > bunny.txt

fail() { echo "FAIL ($case): $*"; exit 1; }
skip() { echo "skipped: $*"; exit 77; }
# Runs raycast, keeping its exit status in $code and its stderr in $errors.
run() { errors=$("$raycast" "$@" 2>&1 >/dev/null); code=$?; }
expect_code() { [ "$code" -eq "$1" ] || fail "exit $code, expected $1: $errors"; }
expect_message() { [[ "$errors" == *"$1"* ]] || fail "stderr lacks '$1': $errors"; }
unchanged() { cmp -s "$1" "$2" || fail "$1 was changed"; }
no_temporaries() {
    local left
    left=$(find . -name '.*tmp*' -o -name '*.tmp-*' | head -5)
    [ -z "$left" ] || fail "temporary files left behind: $left"
}
# A reader of FIFO $1 into $2 (at most $3 bytes), running once this returns.
start_reader() {
    python3 "$here/fifo_reader.py" "$1" "$2" "$2.ready" ${3:+"$3"} &
    for _ in $(seq 200); do [ -e "$2.ready" ] && return; sleep 0.05; done
    fail "the FIFO reader did not start"
}
render_reference() { "$raycast" --quiet "$@" reference.bmp || fail "the reference render failed"; }

# An output that is an input: refused with both names, exit 2, input intact.
refused_as_input() {
    local original=$1; shift
    cp "$original" before
    run "$@"
    expect_code 2
    expect_message "refusing to overwrite an input"
    unchanged before "$original"
    no_temporaries
}

case $case in
out_is_scene) refused_as_input scene.txt scene.txt scene.txt ;;
out_is_scene_dotslash) refused_as_input scene.txt scene.txt ./scene.txt ;;
out_is_scene_symlink) ln -s scene.txt link.bmp; refused_as_input scene.txt scene.txt link.bmp ;;
out_is_scene_hardlink) ln scene.txt hard.bmp; refused_as_input scene.txt scene.txt hard.bmp ;;
out_is_mesh) refused_as_input mesh/bunny_1k.obj bunny.txt mesh/../mesh/bunny_1k.obj ;;
depth_is_scene) refused_as_input scene.txt --depth scene.txt scene.txt out.bmp ;;
normals_is_mesh) refused_as_input mesh/bunny_1k.obj --normals mesh/bunny_1k.obj bunny.txt out.bmp ;;
stdout_is_scene)
    cp scene.txt before
    "$raycast" scene.txt - >> scene.txt 2>err; code=$?; errors=$(cat err)
    expect_code 2; expect_message "refusing to overwrite an input"; unchanged before scene.txt ;;
merge_out_is_tile)
    "$raycast" --quiet --tile 0/2 scene.txt 0.tile && "$raycast" --quiet --tile 1/2 scene.txt 1.tile || fail "tiles"
    refused_as_input 1.tile merge 1.tile 0.tile 1.tile ;;
diff_out_is_a)
    render_reference scene.txt
    refused_as_input reference.bmp diff reference.bmp reference.bmp --out reference.bmp ;;
diff_out_is_b)
    render_reference scene.txt; cp reference.bmp b.bmp; ln -s b.bmp picture.bmp
    refused_as_input b.bmp diff reference.bmp b.bmp --out picture.bmp ;;
outputs_alias)
    printf precious > d.bmp
    run --depth d.bmp --normals ./d.bmp scene.txt out.bmp
    expect_code 2; expect_message "are the same file"
    [ "$(cat d.bmp)" = precious ] || fail "d.bmp changed"; [ ! -e out.bmp ] || fail "out.bmp written"
    run --depth out.bmp scene.txt ./out.bmp
    expect_code 2; expect_message "are the same file"; no_temporaries ;;
aux_name_too_long)
    printf precious > out.bmp
    run --depth "$(printf 'd%.0s' {1..300}).bmp" scene.txt out.bmp
    expect_code 4; expect_message "name too long"
    [ "$(cat out.bmp)" = precious ] || fail "OUT replaced although --depth failed"; no_temporaries ;;
aux_folder_missing)
    printf precious > out.bmp
    run --normals no/such/n.bmp scene.txt out.bmp
    expect_code 2; expect_message "does not exist"
    [ "$(cat out.bmp)" = precious ] || fail "OUT replaced although --normals failed"; no_temporaries ;;
out_folder_is_file)
    # A path through a file is a usage mistake, as a missing folder is; the
    # file is named and left as it was.
    cp scene.txt kept.txt
    run scene.txt scene.txt/sub/out.bmp
    expect_code 2; expect_message "output folder 'scene.txt' of OUT 'scene.txt/sub/out.bmp' is a file, not a folder"
    unchanged scene.txt kept.txt; no_temporaries ;;
file_too_large)
    # A file size limit (ulimit -f, in KiB in bash) under the image's size:
    # EFBIG is reported, SIGXFSZ does not kill the run.
    printf precious > out.bmp
    errors=$(ulimit -f 40; "$raycast" scene.txt out.bmp 2>&1); code=$?
    expect_code 4; expect_message "File too large"
    [ "$(cat out.bmp)" = precious ] || fail "OUT changed"; no_temporaries ;;
file_too_large_midway)
    # The limit (80 KiB) falls after the first piece the BMP is written in
    # (PieceWriter, 64 KiB) and before its end (120 KB): the same error, and
    # the temporary file that took the pieces is gone.
    printf precious > out.bmp
    errors=$(ulimit -f 80; "$raycast" scene.txt out.bmp 2>&1); code=$?
    expect_code 4; expect_message "File too large"
    [ "$(cat out.bmp)" = precious ] || fail "OUT changed"; no_temporaries ;;
stream_fails_nothing_replaced)
    # OUT is a FIFO whose reader leaves after 10 bytes: the failed stream
    # write comes before any rename, so --depth's existing file stays.
    mkfifo pipe; printf precious > d.bmp
    start_reader pipe got 10
    run --depth d.bmp bunny.txt pipe
    wait
    expect_code 4; expect_message "Broken pipe"
    [ "$(cat d.bmp)" = precious ] || fail "--depth replaced although OUT failed"; no_temporaries ;;
replaced_holds_only_its_bytes)
    # A file that replaces another gets blocks for its size before it is
    # written (output_set.cpp, reserveBlocks): the same bytes as a fresh
    # file, and no more blocks than one.
    for ext in bmp ppm png; do
        "$raycast" --quiet scene.txt "fresh.$ext" || fail "the fresh render (.$ext)"
        head -c 1000000 /dev/zero > "out.$ext"
        run scene.txt "out.$ext"; expect_code 0
        cmp -s "out.$ext" "fresh.$ext" || fail "the replaced .$ext is not the image"
        blocks=$(stat -c %b "out.$ext") fresh=$(stat -c %b "fresh.$ext")
        ((blocks <= fresh)) || fail "the replaced .$ext holds $blocks blocks, a fresh one $fresh"
    done; no_temporaries ;;
keeps_permissions)
    render_reference scene.txt; printf precious > out.bmp; chmod 640 out.bmp
    run scene.txt out.bmp; expect_code 0; cmp -s out.bmp reference.bmp || fail "not the image"
    [ "$(stat -c %a out.bmp)" = 640 ] || fail "mode $(stat -c %a out.bmp), expected 640" ;;
out_symlink)
    render_reference scene.txt; printf precious > target.bmp; ln -s target.bmp link.bmp
    run scene.txt link.bmp; expect_code 0
    [ -L link.bmp ] || fail "the symlink was replaced by a file"
    cmp -s target.bmp reference.bmp || fail "the symlink's target does not hold the image"; no_temporaries ;;
out_dangling_symlink)
    render_reference scene.txt; mkdir sub; ln -s sub/new.bmp link.bmp
    run scene.txt link.bmp; expect_code 0
    [ -L link.bmp ] || fail "the symlink was replaced"; cmp -s sub/new.bmp reference.bmp || fail "no image at the target" ;;
out_stdout)
    render_reference --depth reference_depth.bmp scene.txt
    "$raycast" --depth d.bmp scene.txt - > piped.bmp || fail "exit $?"
    cmp -s piped.bmp reference.bmp || fail "standard output is not the image"
    cmp -s d.bmp reference_depth.bmp || fail "--depth beside '-' differs"
    "$raycast" scene.txt - | cmp -s - reference.bmp || fail "through a pipe, not the image" ;;
out_stdout_terminal)
    command -v script > /dev/null || skip "needs script (util-linux) for a terminal"
    script -qec "'$raycast' scene.txt -; echo \"exit \$?\"" /dev/null > typescript 2>&1
    grep -q "exit 2" typescript || fail "not refused: $(head -c 300 typescript | tr -c '[:print:]\n' '?')"
    grep -q "terminal" typescript || fail "no message naming the terminal" ;;
out_stdout_closed)
    errors=$("$raycast" scene.txt - 2>&1 >&-); code=$?
    expect_code 4; expect_message "standard output is closed" ;;
out_fifo)
    render_reference scene.txt; mkfifo pipe
    start_reader pipe got.bmp
    run scene.txt pipe; wait
    expect_code 0; [ -p pipe ] || fail "the FIFO was replaced"
    cmp -s got.bmp reference.bmp || fail "the reader did not get the image" ;;
out_fifo_no_reader)
    mkfifo pipe
    errors=$(timeout 20 "$raycast" scene.txt pipe 2>&1); code=$?
    [ "$code" -ne 124 ] || fail "waited for a reader"
    expect_code 4; expect_message "no process reads"; [ -p pipe ] || fail "the FIFO was replaced" ;;
out_fifo_other_extension)
    # A stream's name may leave the format out, not name another: refused
    # before the render, as a file of that name is; its reader gets nothing.
    mkfifo out.jpg
    start_reader out.jpg got.bin
    errors=$(timeout 20 "$raycast" scene.txt out.jpg 2>&1); code=$?
    kill $(jobs -p) 2> /dev/null; wait  # (raycast never opened it: the reader waits for a writer)
    expect_code 2; expect_message "cannot tell the image format of 'out.jpg'"
    [ -p out.jpg ] || fail "the FIFO was replaced"
    [ ! -s got.bin ] || fail "the reader got $(wc -c < got.bin) bytes" ;;
out_fifo_other_extension_no_reader)
    # The name is refused before the FIFO is opened (which would wait for a
    # reader, or report none): the same refusal as with a reader.
    mkfifo out.jpg
    errors=$(timeout 20 "$raycast" scene.txt out.jpg 2>&1); code=$?
    [ "$code" -ne 124 ] || fail "waited for a reader"
    expect_code 2; expect_message "cannot tell the image format of 'out.jpg'"; [ -p out.jpg ] || fail "the FIFO was replaced" ;;
aux_stream_takes_format)
    # --depth, --normals and --samples-map on a stream without an extension
    # take --format's format, as OUT does; a file keeps its extension's.
    "$raycast" --quiet --format png scene.txt ref.png --depth ref_depth.png || fail "the reference render"
    "$raycast" --quiet --format png --depth - scene.txt out.png > piped || fail "exit $?"
    cmp -s piped ref_depth.png || fail "--depth - is not the PNG depth image: $(head -c 4 piped | od -An -c)"
    mkfifo pipe; start_reader pipe got
    run --format png --normals pipe scene.txt out2.png; wait; expect_code 0
    [ "$(head -c 4 got | od -An -tx1 | tr -d ' ')" = 89504e47 ] || fail "the --normals FIFO got no PNG"
    run --format png --depth d.bmp scene.txt out3.png; expect_code 0
    [ "$(head -c 2 d.bmp)" = BM ] || fail "d.bmp is not a BMP" ;;
out_symlink_other_format)
    # A link whose name says another format than its target's is refused:
    # the target would hold bytes its name does not promise.
    printf precious > frame.bmp; ln -s frame.bmp latest.png; ln -s missing.png dangling.bmp
    run scene.txt latest.png
    expect_code 2; expect_message "OUT 'latest.png' is a link to"; expect_message "frame.bmp"
    [ "$(cat frame.bmp)" = precious ] || fail "frame.bmp changed"
    run scene.txt dangling.bmp
    expect_code 2; expect_message "is a link to"; [ ! -e missing.png ] || fail "missing.png was created"
    "$raycast" --quiet --tile 0/1 scene.txt 0.tile || fail "tile"
    run merge latest.png 0.tile; expect_code 2; expect_message "is a link to"
    [ "$(cat frame.bmp)" = precious ] || fail "frame.bmp changed by merge"; no_temporaries ;;
merge_stream_format)
    "$raycast" --quiet scene.txt reference.png || fail "the reference render failed"
    "$raycast" --quiet --tile 0/2 scene.txt 0.tile && "$raycast" --quiet --tile 1/2 scene.txt 1.tile || fail "tiles"
    "$raycast" merge --format png - 0.tile 1.tile > merged || fail "exit $?"
    cmp -s merged reference.png || fail "merge --format png - is not the PNG of the render" ;;
out_char_device)
    [ "$(id -u)" -eq 0 ] || skip "needs root (mknod)"
    mknod null c 1 3 || skip "needs root (mknod failed)"
    run scene.txt null; expect_code 0
    [ -c null ] || fail "the character device was replaced by a file"; no_temporaries ;;
out_socket)
    python3 -c 'import socket,sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' sock || skip "needs python3"
    run scene.txt sock; expect_code 2; expect_message "is a socket"; [ -S sock ] || fail "the socket was replaced" ;;
out_immutable)
    [ "$(id -u)" -eq 0 ] || skip "needs root (chattr)"
    printf precious > out.bmp
    chattr +i out.bmp 2> /dev/null || skip "the file system has no immutable flag"
    run bunny.txt out.bmp
    chattr -i out.bmp
    expect_code 4; expect_message "immutable"
    [[ "$errors" != *Success* ]] || fail "the error text was lost: $errors"
    [ "$(cat out.bmp)" = precious ] || fail "OUT changed"; no_temporaries ;;
stderr_closed_pipe)
    # A warning (scene08 names a texture) written to a pipe nobody reads: EPIPE,
    # not SIGPIPE, and the render completes.
    render_reference "$testcases/scene08_triangles.txt"
    python3 - "$raycast" "$testcases/scene08_triangles.txt" out.bmp <<'EOF' || fail "SIGPIPE or failure: $(cat status 2>/dev/null)"
import os, subprocess, sys
r, w = os.pipe()
os.close(r)
code = subprocess.run(sys.argv[1:], stderr=w, stdout=subprocess.DEVNULL).returncode
open("status", "w").write(str(code))
sys.exit(0 if code == 0 else 1)
EOF
    cmp -s out.bmp reference.bmp || fail "not the image" ;;
signal_*)
    # The signal arrives while OUT (a FIFO whose reader holds it open but does
    # not read) blocks the commit and --depth's temporary file is complete.
    signal=${case#signal_}
    set -m  # background jobs keep SIGINT and SIGQUIT
    mkfifo pipe; exec 7<> pipe
    "$raycast" --quiet --size 300 300 --depth d.bmp bunny.txt pipe 2> err & pid=$!
    for _ in $(seq 100); do [ -n "$(find . -name '.d.bmp.tmp-*')" ] && break; sleep 0.1; done
    [ -n "$(find . -name '.d.bmp.tmp-*')" ] || { kill "$pid"; fail "no temporary file appeared"; }
    kill -s "$signal" "$pid"; wait "$pid"; code=$?
    exec 7<&-
    [ "$code" -gt 128 ] || fail "exit $code: not ended by SIG$signal: $(cat err)"
    [ ! -e d.bmp ] || fail "--depth was written"; no_temporaries ;;
*) echo "unknown case $case"; exit 2 ;;
esac
echo "pass ($case)"
