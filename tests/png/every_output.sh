#!/usr/bin/env bash
# Every image raycast writes takes its format from its name: OUT, --depth,
# --normals, merge's OUT and diff --out, as PNG and PPM, hold the pixels of
# the BMPs written the same way (and start with their format's magic bytes).
#
#   every_output.sh RAYCAST SCENE WORK_DIR
set -euo pipefail
raycast=$1 scene=$2
mkdir -p "$3"
work=$(mktemp -d "$3/every_output.XXXXXX")
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
magic_is() {  # FILE FORMAT
  local want
  case $2 in bmp) want=424d ;; png) want=89504e47 ;; ppm) want=5036 ;; esac
  [[ $(head -c $((${#want} / 2)) "$1" | od -An -tx1 | tr -d ' \n') == "$want" ]] || fail "$1 is not a $2 file"
}
same() { "$raycast" diff "$1" "$2" >/dev/null || fail "$1 and $2 differ"; }

"$raycast" --quiet --depth "$work/d.bmp" --normals "$work/n.bmp" "$scene" "$work/i.bmp"
"$raycast" --quiet --depth "$work/d.png" --normals "$work/n.PPM" "$scene" "$work/i.Png"
"$raycast" --quiet --depth "$work/d.ppm" --normals "$work/n.png" "$scene" "$work/i.ppm"
for f in d n i; do
  for format in bmp png ppm; do
    file=$(ls "$work"/$f.* | grep -i "\.$format\$")
    magic_is "$file" $format
    same "$file" "$work/$f.bmp"
  done
done
"$raycast" --quiet --tile 0/2 "$scene" "$work/0.tile"
"$raycast" --quiet --tile 1/2 "$scene" "$work/1.tile"
for format in png ppm; do
  "$raycast" merge "$work/m.$format" "$work/0.tile" "$work/1.tile"
  magic_is "$work/m.$format" $format
  same "$work/m.$format" "$work/i.bmp"
  "$raycast" diff "$work/i.bmp" "$work/d.bmp" --tolerance 255 --out "$work/x.$format" >/dev/null
  magic_is "$work/x.$format" $format
done
"$raycast" diff "$work/i.bmp" "$work/d.bmp" --tolerance 255 --out "$work/x.bmp" >/dev/null
same "$work/x.png" "$work/x.bmp"
same "$work/x.ppm" "$work/x.bmp"
for bad in "merge $work/m.gif $work/0.tile $work/1.tile" "diff $work/i.bmp $work/i.png --out $work/x.tif"; do
  status=0
  "$raycast" $bad >/dev/null 2>"$work/err" || status=$?
  [[ $status == 2 ]] && grep -q "name it .bmp, .png or .ppm" "$work/err" || fail "raycast $bad: exit $status, $(head -1 "$work/err")"
done
echo "$failures failures"
[[ $failures == 0 ]]
