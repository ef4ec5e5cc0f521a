#!/usr/bin/env bash
# With no thread to be had (the user's process limit reached, so that every
# new thread fails with EAGAIN), a render asked for two threads, and the
# two-thread read of an OBJ file from 16 MiB, go on in the calling thread:
# exit 0 and the bytes of a one-thread render. Runs raycast as nobody under
# RLIMIT_NPROC = 1; skipped (77) without root, setpriv or prlimit, or where
# the limit does not hold. Usage: no_threads.sh RAYCAST
set -u
if [ "$(id -u)" -ne 0 ] || ! command -v setpriv > /dev/null || ! command -v prlimit > /dev/null ||
    ! command -v python3 > /dev/null; then
    echo "skipped: needs root, setpriv, prlimit and python3"
    exit 77
fi
# Where nobody may read and write, with a copy of the binary (a build folder
# may sit in one only root can enter).
work=$(mktemp -d /tmp/raycast_no_threads.XXXXXX) || exit 1
trap 'rm -rf "$work"' EXIT
chmod 777 "$work"
cp "$1" "$work/raycast" && chmod 755 "$work/raycast" || exit 1
raycast=$work/raycast
# (LeakSanitizer's check at exit needs a thread of its own: off there.)
as_nobody() {
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 \
        setpriv --reuid=nobody --regid=nogroup --clear-groups prlimit --nproc=1 -- "$@"
}
# (A shell would retry a refused fork for seconds; Python's thread fails at once.)
if as_nobody python3 -c 'import threading; threading.Thread(target=int).start()' 2> /dev/null; then
    echo "skipped: a process limit of 1 does not hold here"
    exit 77
fi
# A grid of 500 x 500 vertices and its triangles: about 18 MiB of OBJ.
awk 'BEGIN {
    n = 500
    for (y = 0; y < n; y++) for (x = 0; x < n; x++) printf "v %.6f %.6f %.6f\n", x / n - 0.5, y / n - 0.5, (x * y % 7) / 700
    for (y = 0; y < n - 1; y++) for (x = 1; x < n; x++) {
        a = y * n + x
        printf "f %d %d %d\nf %d %d %d\n", a, a + 1, a + n + 1, a, a + n + 1, a + n
    }
}' > "$work/grid.obj"
size=$(stat -c %s "$work/grid.obj")
if [ "$size" -lt $((16 << 20)) ]; then echo "the grid is $size bytes, under 16 MiB: make it larger"; exit 1; fi
sed -e "s|mesh/bunny_1k.obj|$work/grid.obj|" -e 's/Scale  5 5 5/Scale 2 2 2/' \
    "$(dirname "$0")/../../testcases/scene06_bunny_1k.txt" > "$work/grid.txt"
"$raycast" --threads 1 --size 96 96 --quiet "$work/grid.txt" "$work/one.bmp" || { echo "the one-thread render failed"; exit 1; }
as_nobody "$raycast" --threads 2 --size 96 96 --quiet "$work/grid.txt" "$work/denied.bmp"
code=$?
if [ "$code" -ne 0 ]; then echo "with no thread to be had: exit $code"; exit 1; fi
if ! cmp -s "$work/one.bmp" "$work/denied.bmp"; then echo "with no thread to be had: not the one-thread image"; exit 1; fi
echo "with no thread to be had: exit 0, the one-thread image ($size bytes of OBJ)"
