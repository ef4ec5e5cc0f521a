#!/usr/bin/env bash
# Fuzzes the scene parser (with a tiny render and a BVH-versus-brute-force
# check), the OBJ parser, the tile file reader of `raycast merge` and the PNG/PPM readers
# of `raycast diff` (with the zlib encoder and inflater) with libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer.
#
#   tests/fuzz/run.sh [SECONDS]      # SECONDS per target, default 60
#
# 1. configures build-fuzz with clang++ and the sanitizer flags, builds
#    fuzz_scene, fuzz_obj, fuzz_tile and fuzz_png;
# 2. replays every input in tests/fuzz/regressions/{scene,obj,tile,png}/ (stops with
#    status 1 if one still fails, unless RAYCAST_FUZZ_KEEP_GOING=1);
# 3. seeds build-fuzz/corpus/{scene,obj} from testcases/ and tests/malformed/,
#    build-fuzz/corpus/tile and png from tests/fuzz/seeds/tile/ and png/
#    (the corpora are kept and grow from run to run);
# 4. runs each target for SECONDS seconds, one process at a time, from an empty
#    temporary working directory. Findings go to build-fuzz/artifacts/{scene,obj,tile}/;
#    the status is non-zero if any target found a crash, timeout, leak or OOM.
#
# A finding is minimized with
#   (cd "$(mktemp -d)" && /abs/build-fuzz/tests/fuzz/fuzz_scene -minimize_crash=1 -runs=20000 \
#       -exact_artifact_path=/abs/min-input /abs/build-fuzz/artifacts/scene/crash-...)
# and then belongs in tests/fuzz/regressions/scene/ (or obj/).
#
# Environment: RAYCAST_FUZZ_JOBS (build parallelism, default 1: the machine
# may be busy); RAYCAST_FUZZ_KEEP_GOING=1: fuzz even when a regression fails,
# and in libFuzzer's fork mode (-fork=1: one fuzzing child at a time) with
# -ignore_crashes/-ignore_timeouts/-ignore_ooms, so that a known bug does not
# end the run; every finding is still written to build-fuzz/artifacts/.
set -euo pipefail

seconds=${1:-60}
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -eq 0 ]]; then
  echo "usage: $0 [SECONDS]   (a positive number of seconds per target; default 60)" >&2
  exit 2
fi

root=$(cd "$(dirname "$0")/../.." && pwd)
fuzz_src=$root/tests/fuzz
build=$root/build-fuzz
jobs=${RAYCAST_FUZZ_JOBS:-1}
cxx=${CXX_FUZZ:-clang++}
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

echo "== configure and build $build ($cxx)"
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
      -DRAYCAST_FUZZ=ON -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_scene fuzz_obj fuzz_tile fuzz_png

# Every run of a target happens in a fresh empty folder: fuzzed scenes can name
# relative obj_file paths, which the parser also looks up in the working directory.
# TMPDIR points into the scratch folder too: fuzz_scene's temporary scene folder
# (and fork mode's) outlive a crashed process, and go with the scratch folder.
scratch=$(mktemp -d "${TMPDIR:-/tmp}/raycast-fuzz-run.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
empty_dir() {
  local dir
  dir=$(mktemp -d "$scratch/cwd.XXXXXX")
  echo "$dir"
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

common=(-timeout=2 -rss_limit_mb=2048 -max_len=65536)
keep_going=()
if [[ ${RAYCAST_FUZZ_KEEP_GOING:-0} == 1 ]]; then
  keep_going=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
fi

echo "== replay tests/fuzz/regressions"
regression_failures=0
for target in scene obj tile png; do
  shopt -s nullglob
  inputs=("$fuzz_src/regressions/$target"/*)
  shopt -u nullglob
  [[ ${#inputs[@]} -gt 0 ]] || continue
  for input in "${inputs[@]}"; do
    if (cd "$(empty_dir)" && TMPDIR=$scratch "$build/tests/fuzz/fuzz_$target" "${common[@]}" "$input" >"$scratch/replay.log" 2>&1); then
      echo "ok    $target/${input##*/}"
    else
      echo "FAIL  $target/${input##*/}"
      grep -E "ERROR|runtime error|SUMMARY|differ|Group:|SceneBvh:|Mesh:|MeshBvh:" "$scratch/replay.log" | head -8 | sed 's/^/      /'
      regression_failures=$((regression_failures + 1))
    fi
  done
done
if [[ $regression_failures -gt 0 && ${RAYCAST_FUZZ_KEEP_GOING:-0} != 1 ]]; then
  echo "== $regression_failures regression input(s) still fail; fix them first (or RAYCAST_FUZZ_KEEP_GOING=1)"
  exit 1
fi

echo "== seed corpora"
mkdir -p "$build"/corpus/{scene,obj,tile,png} "$build"/artifacts/{scene,obj,tile,png}
cp -f "$root"/testcases/*.txt "$root"/tests/malformed/*.txt "$build/corpus/scene/"
cp -f "$root"/testcases/mesh/*.obj "$root"/tests/malformed/mesh/*.obj "$build/corpus/obj/"
cp -f "$fuzz_src"/seeds/tile/*.tile "$build/corpus/tile/"
cp -f "$fuzz_src"/seeds/png/* "$build/corpus/png/"

status=$([[ $regression_failures -gt 0 ]] && echo 1 || echo 0)
for target in scene obj tile png; do
  echo "== fuzz_$target for $seconds s"
  dict=()
  [[ -f $fuzz_src/$target.dict ]] && dict=(-dict="$fuzz_src/$target.dict")
  log=$build/fuzz_$target.log
  rc=0
  # One fuzzing process (no -jobs/-workers: those would fork children).
  (cd "$(empty_dir)" && TMPDIR=$scratch exec "$build/tests/fuzz/fuzz_$target" "${common[@]}" \
        -max_total_time="$seconds" "${dict[@]}" \
        -artifact_prefix="$build/artifacts/$target/" -print_final_stats=1 -report_slow_units=1 \
        "${keep_going[@]}" "$build/corpus/$target") >"$log" 2>&1 || rc=$?
  grep -E "INITED|DONE|Slowest|ERROR|SUMMARY|runtime error|differ|artifact|stat::" "$log" | head -30 || true
  if [[ $rc -ne 0 ]] || grep -q "^CRASH: " "$log"; then
    echo "== fuzz_$target FOUND A BUG (status $rc): see $log and $build/artifacts/$target/"
    status=1
  fi
done
exit "$status"
