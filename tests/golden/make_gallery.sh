#!/usr/bin/env bash
# Writes README's gallery, tests/golden/png/NAME.png for every testcases/NAME.txt,
# with raycast itself, and checks each against its golden BMP (png.gallery.*
# keeps checking that they stay the goldens' pixels).
#
#   tests/golden/make_gallery.sh [RAYCAST]      (default: build/raycast)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
raycast=${1:-$root/build/raycast}
for scene in "$root"/testcases/*.txt; do
  name=$(basename "$scene" .txt)
  "$raycast" --quiet "$scene" "$root/tests/golden/png/$name.png"
  "$raycast" diff "$root/tests/golden/png/$name.png" "$root/tests/golden/$name.bmp" >/dev/null
  echo "tests/golden/png/$name.png"
done
