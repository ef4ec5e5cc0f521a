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
# A signal the caller ignores (nohup's SIGHUP) stays ignored: the render
# goes on to the end and writes OUT.
sed -e 's/width 2000/width 600/' -e 's/height 2000/height 600/' "$work/long.txt" > "$work/mid.txt"
printf 'precious' > "$work/out/image.bmp"
(trap '' HUP; exec "$raycast" --accel none --threads 1 --quiet "$work/mid.txt" "$work/out/image.bmp") &
pid=$!
sleep 0.5
# While it runs: SIGHUP still ignored and not caught, SIGTERM caught (bit
# N - 1 of the masks in /proc/PID/status is signal N).
if [ -r "/proc/$pid/status" ]; then
    ignored=$(awk '/^SigIgn:/ {print $2}' "/proc/$pid/status")
    caught=$(awk '/^SigCgt:/ {print $2}' "/proc/$pid/status")
    hup=$(( 1 << ($(kill -l HUP) - 1) )) term=$(( 1 << ($(kill -l TERM) - 1) ))
    if (( (0x$ignored & hup) == 0 || (0x$caught & hup) != 0 )); then
        echo "ignored SIGHUP: not left ignored (SigIgn $ignored, SigCgt $caught)"; status=1
    fi
    if (( (0x$caught & term) == 0 )); then echo "SIGTERM not caught beside an ignored SIGHUP"; status=1; fi
fi
kill -s HUP "$pid"
wait "$pid"
code=$?
if [ "$code" -ne 0 ]; then echo "ignored SIGHUP: exit $code, want 0"; status=1; fi
if printf precious | cmp -s - "$work/out/image.bmp"; then echo "ignored SIGHUP: OUT not written"; status=1; fi
echo "ignored SIGHUP: exit $code, OUT written"
exit $status
