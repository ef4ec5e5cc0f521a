#!/usr/bin/env bash
# tests/bench/tradeoff.sh - the speed/accuracy trade of samples per pixel, of
# adaptive sampling and of the scalar type: for every scene and every setting
# (--spp 1, 4, 16, 64 in the double build and in the float build; --adaptive
# at a sweep of --threshold in the double build), the render time, the rays
# and the error against a reference rendered in double with --spp 256. A measuring script,
# not a test (not in CTest): it fails only when it cannot measure.
#
# Needs bash, cmake, a C++ compiler and python3 (standard library only).
set -euo pipefail
export LC_ALL=C

usage() {
    cat <<'EOF'
usage: tests/bench/tradeoff.sh [options]

Builds the double build (build/) and the float build (build-float/, RAYCAST_REAL=float),
both Release, then for each scene:
  * renders a reference with build/raycast --spp REF_SPP (double);
  * for each build and each SPP: RUNS runs of
      raycast --spp SPP --threads THREADS --stats --quiet SCENE OUT.bmp
    and for each THRESHOLD, in the double build, RUNS runs of
      raycast --adaptive --threshold THRESHOLD --threads THREADS --stats ...
    keeping the median of the runs' render_s and their rays (--stats), and
    compares the image with the reference: RMSE in levels (over all channels),
    the largest channel error, and the share of pixels with a channel off by
    more than 2 levels.
Prints a Markdown table (also written to build/tradeoff/tradeoff.md) and draws
time against RMSE, log-log, one point per setting (build, spp or threshold) over all scenes,
into build/tradeoff/tradeoff.svg. Images and logs stay in build/tradeoff/.

Scenes: the 7 course testcases (testcases/scene0[1-7]*.txt), bench_bunny_512 and
bench_dragon_512 from SHARED_DIR/bench, and stability scenes (tests/stability/scenes):
ground_sphere, grazing_plane_roll, grid_bumpy, icosphere_outside, fov_0_01 and
translate_1e5 (a scene 1e5 away from the origin, where float loses).

options:
  --quick            fewer scenes (scene01, scene06, scene07, bench_bunny_512,
                     ground_sphere, translate_1e5), SPP 1 4 16, REF_SPP 64
  --runs N           runs per setting (default 3); the median is reported
  --threads N        render threads (default 2)
  --spp "A B ..."    the settings (default "1 4 16 64")
  --thresholds "A B ..."  the --adaptive thresholds, in levels (default
                     "4 2 1 0.5"; "" for none), at the default --min-spp/--max-spp
  --ref-spp N        the reference's samples per pixel (default 256)
  --no-build         use build/raycast and build-float/raycast as they are
  --no-float         leave the float build out
  -h, --help         this help

environment: SHARED_DIR (default PROJECT/../shared), only read.
Exit status: 0 when everything was measured, 1 when some run failed (the table
is written all the same), 2 on bad usage or when a build fails.
EOF
}

project=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
shared=${SHARED_DIR:-$project/../shared}
quick=0 runs=3 threads=2 spp_list="1 4 16 64" ref_spp=256 build=1 spp_given=0 ref_given=0
thresholds="4 2 1 0.5" float=1
while (($#)); do
    case $1 in
        --quick) quick=1 ;;
        --runs) runs=${2:?--runs needs a value}; shift ;;
        --threads) threads=${2:?--threads needs a value}; shift ;;
        --spp) spp_list=${2:?--spp needs a value}; spp_given=1; shift ;;
        --thresholds) thresholds=${2?--thresholds needs a value}; shift ;;
        --ref-spp) ref_spp=${2:?--ref-spp needs a value}; ref_given=1; shift ;;
        --no-build) build=0 ;;
        --no-float) float=0 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "tradeoff.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    esac
    shift
done
if ((quick)); then
    ((spp_given)) || spp_list="1 4 16"
    ((ref_given)) || ref_spp=64
fi
for n in $runs $threads $ref_spp $spp_list; do
    [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "tradeoff.sh: '$n' is not a positive count" >&2; exit 2; }
done
for t in $thresholds; do
    [[ $t =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "tradeoff.sh: '$t' is not a threshold in levels" >&2; exit 2; }
done

out=$project/build/tradeoff
mkdir -p "$out/images" "$out/logs"

builds=(build)
((float)) && builds+=(build-float)
if ((build)); then
    echo "== building ${builds[*]} (build-float: RAYCAST_REAL=float), Release" >&2
    for b in "${builds[@]}"; do
        extra=()
        [[ $b == build-float ]] && extra=(-DRAYCAST_REAL=float)
        { cmake -S "$project" -B "$project/$b" -DCMAKE_BUILD_TYPE=Release "${extra[@]}" &&
          cmake --build "$project/$b" -j2 --target raycast; } >>"$out/logs/build.log" 2>&1 ||
            { echo "tradeoff.sh: build failed, see $out/logs/build.log" >&2; exit 2; }
    done
fi
for b in "${builds[@]}"; do
    [[ -x $project/$b/raycast ]] || { echo "tradeoff.sh: $project/$b/raycast missing" >&2; exit 2; }
done

stab=$project/tests/stability/scenes
scenes=()
if ((quick)); then
    scenes+=("$project"/testcases/scene01_basic.txt "$project"/testcases/scene06_bunny_1k.txt
             "$project"/testcases/scene07_shine.txt "$shared/bench/bench_bunny_512.txt"
             "$stab/ground_sphere.txt" "$stab/translate_1e5.txt")
else
    scenes+=("$project"/testcases/scene0[1-7]*.txt "$shared/bench/bench_bunny_512.txt"
             "$shared/bench/bench_dragon_512.txt")
    for s in ground_sphere grazing_plane_roll grid_bumpy icosphere_outside fov_0_01 translate_1e5; do
        scenes+=("$stab/$s.txt")
    done
fi
for s in "${scenes[@]}"; do
    [[ -f $s ]] || { echo "tradeoff.sh: scene $s missing" >&2; exit 2; }
done

# Every run's figures, one per line: scene build setting run render_s rays image
# (setting: "spp N" or "adaptive T")
raw=$out/raw.tsv
: >"$raw"
failed=0

# run NAME BUILD SETTING RUN SCENE -> appends to raw.tsv (obj_file paths
# resolve beside the scene file, so scenes run from where they are)
run() {
    local name=$1 b=$2 setting=$3 k=$4 scene=$5
    local tag=${setting// /} args
    case $setting in
        spp*) args=(--spp "${setting#spp }") ;;
        adaptive*) args=(--adaptive --threshold "${setting#adaptive }") ;;
    esac
    local image=$out/images/$name.$b.$tag.bmp log=$out/logs/$name.$b.$tag.run$k.log
    if "$project/$b/raycast" "${args[@]}" --threads "$threads" --stats --quiet "$scene" "$image" 2>"$log"; then
        local t rays
        t=$(sed -n 's/^render_s: //p' "$log")
        rays=$(sed -n 's/^rays: //p' "$log")
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$b" "$setting" "$k" "$t" "$rays" "$image" >>"$raw"
    else
        echo "tradeoff.sh: run failed: $b ${args[*]} $scene (see $log)" >&2
        failed=1
    fi
}

for scene in "${scenes[@]}"; do
    name=$(basename "$scene" .txt)
    echo "== $name: reference (double, --spp $ref_spp)" >&2
    ref=$out/images/$name.reference.bmp
    "$project/build/raycast" --spp "$ref_spp" --threads "$threads" --quiet "$scene" "$ref" \
        2>"$out/logs/$name.reference.log" ||
        { echo "tradeoff.sh: reference of $scene failed" >&2; failed=1; continue; }
    for spp in $spp_list; do
        # the two builds alternate, run by run, so that load on the shared
        # machine hits both alike
        for ((k = 1; k <= runs; k++)); do
            run "$name" build "spp $spp" "$k" "$scene"
            ((float)) && run "$name" build-float "spp $spp" "$k" "$scene"
        done
        echo "   --spp $spp done" >&2
    done
    for t in $thresholds; do
        for ((k = 1; k <= runs; k++)); do
            run "$name" build "adaptive $t" "$k" "$scene"
        done
        echo "   --adaptive --threshold $t done" >&2
    done
done

python3 "$project/tests/bench/tradeoff_report.py" "$raw" "$out" "$ref_spp" "$threads" "$runs" || failed=1
exit $failed
