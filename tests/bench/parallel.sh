#!/usr/bin/env bash
# tests/bench/parallel.sh - renders a bench scene as N tiles, each its own
# process, run by GNU parallel; merges them and checks the merged image
# against the whole render, byte for byte. Prints the times. A measuring
# script, not part of CTest; needs GNU parallel (apt-get install parallel).
#
#   tests/bench/parallel.sh [SCENE] [N] [JOBS]
#
# SCENE  default ../shared/bench/bench_bunny.txt (1920x1080, 69k triangles)
# N      tiles, default 8
# JOBS   processes at once, default: hardware threads; each renders with
#        --threads 1, so JOBS processes use what the whole render uses
# Exit status 0 when the merged image equals the whole render, 1 when not,
# 2 on bad usage or a failed step.
set -euo pipefail
export LC_ALL=C

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/../shared/bench/bench_bunny.txt}
tiles=${2:-8}
jobs=${3:-$(nproc)}
die() { echo "parallel.sh: error: $*" >&2; exit 2; }
[[ $tiles =~ ^[1-9][0-9]*$ ]] || die "N must be a positive count, not '$tiles'"
[[ $jobs =~ ^[1-9][0-9]*$ ]] || die "JOBS must be a positive count, not '$jobs'"
[[ -r $scene ]] || die "cannot read the scene '$scene'"

command -v parallel >/dev/null || die "GNU parallel is missing: apt-get install parallel"
parallel --version | head -1 | grep -q "GNU parallel" || die "'parallel' is not GNU parallel (moreutils has one too)"

echo "== build (Release)" >&2
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release >/dev/null || die "cmake failed"
cmake --build "$root/build" -j"$(nproc)" --target raycast >/dev/null || die "build failed"
raycast=$root/build/raycast

work=$(mktemp -d "${TMPDIR:-/tmp}/raycast-parallel.XXXXXX")
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.3f}')" "$1" "$2"; }

echo "== whole render, --threads $jobs" >&2
t0=$(now)
"$raycast" --quiet --threads "$jobs" "$scene" "$work/whole.bmp" || die "the whole render failed"
t1=$(now)

echo "== $tiles tiles, $jobs at a time, by GNU parallel" >&2
# --halt now,fail=1: one failed tile stops the rest; merge would refuse the set anyway.
seq 0 $((tiles - 1)) | parallel --jobs "$jobs" --halt now,fail=1 \
    "$raycast" --quiet --threads 1 --tile "{}/$tiles" "$scene" "$work/{}.tile" || die "a tile failed"
t2=$(now)
"$raycast" merge "$work/merged.bmp" "$work"/*.tile || die "merge failed"
t3=$(now)

same=yes
cmp -s "$work/whole.bmp" "$work/merged.bmp" || same=no
cat <<REPORT
scene: $scene
tiles: $tiles
jobs: $jobs
whole_render_s: $(elapsed "$t0" "$t1")
tiles_s: $(elapsed "$t1" "$t2")
merge_s: $(elapsed "$t2" "$t3")
identical: $same
REPORT
[[ $same == yes ]] || { echo "parallel.sh: the merged image differs from the whole render" >&2; exit 1; }
