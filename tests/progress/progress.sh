#!/usr/bin/env bash
# The progress bar is shown on a terminal's stderr, and only there: for a
# render that runs longer than about a second, not with --quiet, not for a
# short render, and never when stderr is a file or a pipe. The terminal is a
# pseudo-terminal from util-linux's `script`. Usage: progress.sh RAYCAST WORKDIR
set -u
raycast=$1
work=$2
command -v script >/dev/null || { echo "no 'script' (util-linux): cannot make a terminal"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
testcases=$(cd "$(dirname "$0")/../../testcases" && pwd)
# Brute force over a 1k-triangle mesh at 800x800 on one thread: some seconds.
sed -e 's/width 200/width 800/' -e 's/height 200/height 800/' -e "s|mesh/bunny_1k.obj|$testcases/mesh/bunny_1k.obj|" \
    "$testcases/scene06_bunny_1k.txt" > "$work/long.txt"
long=("$raycast" --accel none --threads 1 "$work/long.txt")
short=("$raycast" "$testcases/scene01_basic.txt")

# on_terminal OUTFILE CMD...: runs CMD with stdin, stdout and stderr on a pseudo-terminal,
# writing what it printed to OUTFILE; returns CMD's exit status.
on_terminal() {
    local out=$1; shift
    script -qec "$(printf '%q ' "$@")" /dev/null > "$out" </dev/null
}
status=0
fail() { echo "FAIL: $*"; status=1; }

start=$EPOCHREALTIME
on_terminal "$work/long.tty" "${long[@]}" "$work/long.bmp" || fail "the long render failed: $(cat "$work/long.tty")"
seconds=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')
echo "long render on a terminal: ${seconds} s"
grep -q '100%' "$work/long.tty" || fail "no bar reaching 100% on the terminal: '$(tr '\r' '\n' < "$work/long.tty" | tail -n 3)'"
grep -q 's left' "$work/long.tty" || fail "the bar gives no remaining time"
[ -s "$work/long.bmp" ] || fail "no image from the long render"

on_terminal "$work/quiet.tty" "${long[@]}" --quiet "$work/quiet.bmp" || fail "the --quiet render failed"
[ -s "$work/quiet.tty" ] && fail "--quiet printed on the terminal: '$(tr '\r' '\n' < "$work/quiet.tty" | tail -n 3)'"
cmp -s "$work/long.bmp" "$work/quiet.bmp" || fail "--quiet changed the image"

on_terminal "$work/short.tty" "${short[@]}" "$work/short.bmp" || fail "the short render failed"
[ -s "$work/short.tty" ] && fail "a short render printed on the terminal: '$(cat "$work/short.tty")'"

"${long[@]}" "$work/pipe.bmp" 2> "$work/pipe.err" | cat > "$work/pipe.out" || fail "the render to a pipe failed"
[ -s "$work/pipe.err" ] && fail "stderr to a file got output: '$(head -c 200 "$work/pipe.err")'"
[ -s "$work/pipe.out" ] && fail "stdout got output: '$(head -c 200 "$work/pipe.out")'"
cmp -s "$work/long.bmp" "$work/pipe.bmp" || fail "the image differs with stderr on a file"

[ $status -eq 0 ] && echo "bar on a terminal for a long render; nothing with --quiet, for a short render, or off a terminal"
exit $status
