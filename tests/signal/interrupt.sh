#!/usr/bin/env bash
# A render interrupted by SIGINT (and one by SIGTERM) leaves an existing OUT
# untouched and no temporary file behind. Usage: interrupt.sh RAYCAST WORKDIR
set -u
# Job control, so that background jobs do not start with SIGINT ignored.
set -m
raycast=$1
work=$2
rm -rf "$work" && mkdir -p "$work/out"
# Brute force over a 1k-triangle mesh at 2000x2000 runs for seconds.
sed -e 's/width 200/width 2000/' -e 's/height 200/height 2000/' \
    -e "s|mesh/bunny_1k.obj|$(cd "$(dirname "$0")/../../testcases" && pwd)/mesh/bunny_1k.obj|" \
    "$(dirname "$0")/../../testcases/scene06_bunny_1k.txt" > "$work/long.txt"
status=0
for signal in INT TERM; do
    printf 'precious' > "$work/out/image.bmp"
    "$raycast" --accel none --threads 1 --quiet "$work/long.txt" "$work/out/image.bmp" &
    pid=$!
    sleep 0.5
    kill -s "$signal" "$pid"
    wait "$pid"
    code=$?
    if [ "$code" -eq 0 ]; then echo "SIG$signal: the render finished before the signal; make it longer"; status=1; fi
    if ! printf precious | cmp -s - "$work/out/image.bmp"; then echo "SIG$signal: OUT was touched"; status=1; fi
    left=$(ls -A "$work/out" | grep -v '^image.bmp$')
    if [ -n "$left" ]; then echo "SIG$signal: left behind: $left"; status=1; fi
    echo "SIG$signal: exit $code, OUT untouched, nothing left behind"
done
exit $status
