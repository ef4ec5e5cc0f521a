#!/usr/bin/env bash
# tests/bench/run.sh - measures raycast on the bench scenes beside the Embree
# anchor, and the course testcases; prints the Markdown tables of
# docs/PERFORMANCE.md (tests/bench/report.py). A measuring script, not a test.
#
# The machine is shared and noisy, so the runs go in rounds: round k runs every
# selected scene once with each program (raycast, then the anchor), and
# report.py compares run k with run k of the same round.
set -euo pipefail
export LC_ALL=C   # '.' as the decimal point in $EPOCHREALTIME

usage() {
    cat <<'EOF'
usage: tests/bench/run.sh [--quick] [--scenes "A B ..."] [--runs N] [--no-build] [--no-embree] [--report-only]

Builds raycast (Release, build/) and the Embree anchor (../shared/anchors), then
  * bench scenes (1920x1080), RUNS rounds of
      raycast --threads 2 --accel auto --stats --quiet SCENE OUT.bmp
      embree_bench SCENE --quality medium --modes single,p16 --threads 2 --build-threads 2
    (and both with --threads 1 on bunny, bunny_multi and synth4m, for thread
    scaling and the several objects' ratio at one thread; one untimed
    --normals run per scene for the share of pixels that hit);
  * the course testcases: whole-process wall time, 11 runs each.
The tables go to stdout and build/bench/results.md, the per-run figures to
build/bench/raw.txt (format: tests/bench/report.py), program output to build/bench/logs/.

  --quick            RUNS=1, 3 testcase runs, synth4m left out
  --scenes "A B"     bench scenes of ../shared/bench (bunny dragon igea synth1m synth4m,
                     *_512), of tests/bench/scenes (bunny_multi: the bunny under a
                     Transform with a sphere and a plane; no anchor), 'course' for
                     the testcases (default: all five shared scenes, bunny_multi, course)
  --runs N           rounds (default 5)
  --no-build         measure build/raycast as it is
  --no-embree        raycast alone (no ratios; then Embree need not be installed)
  --report-only      rewrite the tables from build/bench/raw.txt

Needs cmake, g++, python3, /usr/bin/time and, for the anchor, Embree 3:
  apt-get install time libembree-dev
Environment: SHARED_DIR (default PROJECT/../shared, only read), RAYCAST (a binary to
measure instead of building one), RUN_TIMEOUT (seconds per run, default 600).
Exit status: 0, 1 when some run failed (noted under the tables), 2 when it cannot measure.
EOF
}
die() { echo "run.sh: error: $*" >&2; exit 2; }
note() { echo "== $*" >&2; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$here/../.." && pwd)
OUT=$ROOT/build/bench RAW=$ROOT/build/bench/raw.txt THREADS=2 TC_RUNS=11
RUN_TIMEOUT=${RUN_TIMEOUT:-600}
RUNS="" scenes="" quick=0 build=1 embree=1 report_only=0
while (($#)); do
    case $1 in
        --quick) quick=1 TC_RUNS=3 ;;
        --scenes) scenes=${2:?--scenes needs a list}; shift ;;
        --runs) RUNS=${2:?--runs needs a number}; shift ;;
        --no-build) build=0 ;;
        --no-embree) embree=0 ;;
        --report-only) report_only=1 ;;
        -h|--help) usage; exit 0 ;;
        *) usage >&2; die "unknown option '$1'" ;;
    esac
    shift
done
all="bunny dragon igea synth1m synth4m bunny_multi course"
((quick)) && : "${RUNS:=1}" "${scenes:=${all/ synth4m/}}"
: "${RUNS:=5}" "${scenes:=$all}"
[[ $RUNS =~ ^[1-9][0-9]*$ ]] || die "--runs needs a positive number, not '$RUNS'"
report() { python3 "$here/report.py" "$RAW" "$OUT/results.md"; }
if ((report_only)); then [[ -s $RAW ]] || die "no $RAW yet"; report; exit 0; fi

# ---------------------------------------------------------------- tools (installed by hand, see usage)
SHARED=$(cd "${SHARED_DIR:-$ROOT/../shared}" 2>/dev/null && pwd) || die "no shared folder (set SHARED_DIR)"
ANCHOR=$SHARED/anchors/embree_bench.cpp
command -v python3 >/dev/null || die "python3 is missing: apt-get install python3"
[[ -x /usr/bin/time ]] || die "/usr/bin/time is missing: apt-get install time"
if ((embree)) && ! echo '#include <embree3/rtcore.h>' | g++ -E -x c++ - >/dev/null 2>&1; then
    die "Embree 3 is missing: apt-get install libembree-dev (or pass --no-embree)"
fi
mkdir -p "$OUT"/{meshes,scenes,out}
case $OUT in *[[:space:]]*) die "scene files cannot name meshes under '$OUT' (white space)" ;; esac
if [[ -n ${RAYCAST:-} ]]; then build=0; else RAYCAST=$ROOT/build/raycast; fi
if ((build)); then
    note "building raycast (Release), log $OUT/build.log"
    (cd "$ROOT" && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2 --target raycast) \
        >"$OUT/build.log" 2>&1 || { tail -n 20 "$OUT/build.log" >&2; die "the raycast build failed"; }
fi
[[ -x $RAYCAST ]] || die "no $RAYCAST (build it, or drop --no-build)"
# a snapshot: a rebuild of build/ during the runs must not change the program measured
cp "$RAYCAST" "$OUT/raycast.tmp" && mv "$OUT/raycast.tmp" "$OUT/raycast"
EMBREE=$OUT/embree_bench
if ((embree)) && [[ ! -x $EMBREE || $ANCHOR -nt $EMBREE ]]; then
    note "building the Embree anchor (the flags of $SHARED/anchors/build.sh)"
    g++ -O3 -march=native -std=c++17 -o "$EMBREE" "$ANCHOR" -lembree3 -pthread || die "the anchor did not build"
fi

# ---------------------------------------------------------------- scenes
bench=() testcases=()
declare -A anchored
for s in $scenes; do
    [[ $s == course ]] && s=scene0[1-7]
    if [[ $s == scene* ]]; then testcases+=("$ROOT"/testcases/$s*.txt); continue; fi
    src=$SHARED/bench/bench_$s.txt anchored[$s]=$embree
    [[ -f $src ]] || { src=$here/scenes/bench_$s.txt anchored[$s]=0; }   # Spheres, Planes: not for the anchor
    [[ -f $src ]] || die "unknown scene '$s' (not in $SHARED/bench nor in $here/scenes)"
    gens=$(python3 "$here/runs.py" prepare "$src" "$OUT/scenes/bench_$s.txt" "$OUT/meshes" "$SHARED/bench") || exit 2
    while read -r n mesh; do   # synthetic meshes, generated once into build/bench/meshes
        [[ -n $n && ! -f $mesh ]] || continue
        note "generating $mesh ($n triangles)"
        python3 "$SHARED/meshes/gen_mesh.py" "$n" "$mesh.tmp" >&2 && mv "$mesh.tmp" "$mesh" || die "no $mesh"
    done <<<"$gens"
    bench+=("$s")
done

# ---------------------------------------------------------------- measuring
rc_opts=(--accel auto --stats --quiet) tc_opts=(--threads $THREADS --accel auto --quiet)
em_opts=(--quality medium --modes single,p16 --build-threads $THREADS)
git_desc=$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo "not a git checkout")
[[ $RAYCAST == "$ROOT/build/raycast" ]] || git_desc="binary $RAYCAST"
rm -rf "$OUT/logs" && mkdir -p "$OUT/logs"
{
    echo "# raycast benchmark, per-run figures (tests/bench/run.sh; tables: tests/bench/report.py)"
    python3 "$here/runs.py" header "$(dirname "$RAYCAST")/CMakeCache.txt"
    printf '# %s\n' "date: $(date -u '+%Y-%m-%d %H:%M UTC')" "raycast: commit $git_desc" "threads: $THREADS" \
        "embree: $( ((embree)) && echo "${em_opts[*]} --threads $THREADS, built with -O3 -march=native" || echo not run)" \
        "runs: $RUNS" "testcase_runs: $TC_RUNS" "timeout: $RUN_TIMEOUT" "load_start: $(cut -d' ' -f1-3 /proc/loadavg)" \
        "raycast_cmd: raycast --threads $THREADS ${rc_opts[*]} SCENE OUT.bmp" \
        "embree_cmd: embree_bench SCENE ${em_opts[*]} --threads $THREADS" "testcase_cmd: raycast ${tc_opts[*]} SCENE OUT.bmp"
} >"$RAW"
failures=0 direct=0
declare -A dead
# run LABEL SCENE key=value... -- CMD...: one timed run and its raw line. Under /usr/bin/time (peak
# RSS) and timeout; with direct=1 started from bash alone, in the scene's folder entered before the
# clock starts: a testcase takes a few ms, and those tools' own start-up would be a good part of it.
run() {
    local label=$1 scene=$2 keys=() log rc=0 t0 t1; shift 2
    while [[ $1 != -- ]]; do keys+=("$1"); shift; done; shift
    [[ -z ${dead[$label]:-} ]] || return 0   # a failing program fails the same way again
    log=$OUT/logs/$label.$k
    if ((direct)); then
        cd "${scene%/*}"; t0=$EPOCHREALTIME; "$@" >"$log.out" 2>"$log.err" || rc=$?; t1=$EPOCHREALTIME; cd "$ROOT"
    else
        printf '  %-24s run %d  ' "$label" "$k" >&2
        t0=$EPOCHREALTIME
        (cd "${scene%/*}" && exec /usr/bin/time -o "$log.time" -f %M timeout -k 10 "$RUN_TIMEOUT" "$@") \
            >"$log.out" 2>"$log.err" || rc=$?
        t1=$EPOCHREALTIME
    fi
    python3 "$here/runs.py" record "$RAW" "$log" "$t0" "$t1" "$scene" "${keys[@]}" k="$k" rc=$rc \
        >"$( ((direct)) && echo /dev/null || echo /dev/stderr)"
    ((rc == 0)) || { dead[$label]=1; failures=$((failures + 1)); }
}
for ((k = 1; k <= RUNS; k++)); do
    for s in "${bench[@]}"; do
        sf=$OUT/scenes/bench_$s.txt
        for t in $THREADS 1; do   # --threads 1 for the thread scaling and the several objects' ratio
            [[ $t == "$THREADS" || " bunny bunny_multi synth4m " == *" $s "* ]] || continue
            run "$s.raycast-t$t" "$sf" kind=bench scene="$s" prog=raycast threads=$t -- \
                "$OUT/raycast" --threads $t "${rc_opts[@]}" "$sf" "$OUT/out/$s.bmp"
            ((anchored[$s])) || continue
            run "$s.embree-t$t" "$sf" kind=bench scene="$s" prog=embree threads=$t -- \
                "$EMBREE" "$sf" "${em_opts[@]}" --threads $t
        done
    done
done
for s in "${bench[@]}"; do   # the share of pixels that hit (a hit costs more than a miss): untimed
    "$OUT/raycast" --quiet --normals "$OUT/out/$s.normals.bmp" "$OUT/scenes/bench_$s.txt" "$OUT/out/$s.bmp" &&
        echo "kind=coverage scene=$s hit_share=$(python3 "$here/runs.py" hit-share "$OUT/out/$s.normals.bmp")" >>"$RAW"
done
if ((${#testcases[@]})); then
    us=()   # what starting any process costs, measured as the testcases are
    for k in {1..11}; do t0=$EPOCHREALTIME; /bin/true; t1=$EPOCHREALTIME; us+=($((${t1/./} - ${t0/./}))); done
    echo "# process_start_ms: $(printf '%s\n' "${us[@]}" | sort -n | awk 'NR == 6 {printf "%.1f", $1 / 1000}')" >>"$RAW"
    note "course testcases: a warm-up run each (peak RSS), then $TC_RUNS timed rounds"
    for ((k = 0; k <= TC_RUNS; k++)); do
        direct=$((k > 0))
        for f in "${testcases[@]}"; do
            name=$(basename "$f" .txt)
            run "$name" "$f" kind=testcase scene="$name" prog=raycast -- "$OUT/raycast" "${tc_opts[@]}" "$f" "$OUT/out/$name.bmp"
        done
    done
fi
echo "# load_end: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$RAW"
echo >&2
report
((failures == 0)) || { echo "run.sh: $failures run(s) failed: see the notes under the tables" >&2; exit 1; }
