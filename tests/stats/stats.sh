#!/usr/bin/env bash
# --stats prints one `key: value` per line on stderr, with every key the
# benchmark reads, figures that agree with the scene and with each other,
# and changes nothing else: stdout stays empty and the image is the same.
# Usage: stats.sh RAYCAST WORKDIR
set -u
raycast=$1
work=$2
rm -rf "$work" && mkdir -p "$work"
testcases=$(cd "$(dirname "$0")/../../testcases" && pwd)
status=0
fail() { echo "FAIL: $*"; status=1; }

# check NAME EXPECT_TRIANGLES EXPECT_RAYS EXPECT_THREADS BVH(yes|no) ARGS...
check() {
    local name=$1 triangles=$2 rays=$3 threads=$4 bvh=$5; shift 5
    (cd "$testcases" && "$raycast" "$@" --stats "$work/$name.bmp") > "$work/$name.out" 2> "$work/$name.err" ||
        { fail "$name: exit $?: $(cat "$work/$name.err")"; return; }
    (cd "$testcases" && "$raycast" "$@" --quiet "$work/$name.plain.bmp") || fail "$name: the render without --stats failed"
    [ -s "$work/$name.out" ] && fail "$name: stdout got output"
    cmp -s "$work/$name.bmp" "$work/$name.plain.bmp" || fail "$name: --stats changed the image"
    awk -v name="$name" -v triangles="$triangles" -v rays="$rays" -v threads="$threads" -v bvh="$bvh" '
        function bad(msg) { print "FAIL: " name ": " msg; failed = 1 }
        !/^[a-z_]+: [0-9.]+$/ { bad("not a `key: value` line: \"" $0 "\""); next }
        { key = substr($1, 1, length($1) - 1); if (key in v) bad("key twice: " key); v[key] = $2 + 0 }
        END {
            n = split("triangles objects bvh_nodes bin_entries parse_s build_s render_s write_s total_s rays mrays_per_s threads peak_rss_mb", keys, " ")
            for (i = 1; i <= n; ++i) if (!(keys[i] in v)) bad("no " keys[i])
            if (failed) exit 1
            if (v["triangles"] != triangles) bad("triangles " v["triangles"] ", the scene has " triangles)
            if (v["rays"] != rays) bad("rays " v["rays"] ", expected " rays)
            if (v["threads"] != threads) bad("threads " v["threads"] ", asked for " threads)
            if (v["objects"] < 1) bad("objects " v["objects"])
            # The default bins the mesh by the screen (bin_entries) where --accel bvh builds its tree.
            if (bvh == "yes" && v["bvh_nodes"] + v["bin_entries"] < 1) bad("neither BVH nodes nor screen bins")
            if (bvh == "no" && v["bvh_nodes"] + v["bin_entries"] != 0) bad("BVH nodes or bins with --accel none")
            if (v["render_s"] <= 0) bad("render_s " v["render_s"])
            # printed to 6 decimals (times) and 3 (the rate): compare within that rounding
            expect = v["rays"] / v["render_s"] / 1e6
            if (v["mrays_per_s"] < expect * 0.99 - 0.002 || v["mrays_per_s"] > expect * 1.01 + 0.002)
                bad("mrays_per_s " v["mrays_per_s"] " is not rays / render_s / 1e6 = " expect)
            parts = v["parse_s"] + v["build_s"] + v["render_s"] + v["write_s"]
            if (v["total_s"] < parts - 4e-6) bad("total_s " v["total_s"] " below its parts " parts)
            if (v["peak_rss_mb"] <= 0) bad("peak_rss_mb " v["peak_rss_mb"])
            exit failed
        }' "$work/$name.err" || status=1
    echo "$name: $(tr '\n' ' ' < "$work/$name.err")"
}

# The expected counts come from the files themselves, not from raycast.
bunny_faces=$(grep -c '^f ' "$testcases/mesh/bunny_1k.obj")
read -r w h < <(awk '{ for (i = 1; i < NF; ++i) { if ($i == "width") w = $(i + 1); if ($i == "height") h = $(i + 1) } }
                     END { print w, h }' "$testcases/scene06_bunny_1k.txt")
check bunny_bvh "$bunny_faces" $((w * h)) 2 yes --threads 2 scene06_bunny_1k.txt
check bunny_none_spp4 "$bunny_faces" $((w * h * 4)) 1 no --threads 1 --accel none --spp 4 scene06_bunny_1k.txt
check bunny_quiet "$bunny_faces" $((w * h)) 3 yes --threads 3 --quiet scene06_bunny_1k.txt
# Without --threads, every online processor (what std::thread::hardware_concurrency counts).
check bunny_default_threads "$bunny_faces" $((w * h)) "$(getconf _NPROCESSORS_ONLN)" yes scene06_bunny_1k.txt

# A crop's --depth without NEAR FAR casts the whole frame's rays once more for
# its range: they count (3 samples a pixel, the frame's and the 5x4 crop's).
check bunny_crop_depth "$bunny_faces" $((w * h * 3 + 5 * 4 * 3)) 2 yes --threads 2 --spp 3 --crop 2 3 7 7 \
    --depth "$work/crop_depth.bmp" scene06_bunny_1k.txt

# --stats costs no memory per pixel: a uniform render keeps no sample counts
# (4 bytes a pixel). From 2048x2048 to 4096x4096 the peak grows by the image
# and its BMP, 3 bytes a pixel each (6: measured 6.0); the counts made it 10.
peak_at() {
    "$raycast" --quiet --stats --size "$1" "$1" --threads 2 "$testcases/scene03_sphere.txt" "$work/big.bmp" 2>&1 |
        awk '$1 == "peak_rss_mb:" { print $2 }'
    rm -f "$work/big.bmp"
}
small=$(peak_at 2048) large=$(peak_at 4096)
awk -v small="$small" -v large="$large" 'BEGIN {
    if (small == "" || large == "") { print "FAIL: big: no peak_rss_mb"; exit 1 }
    per = (large - small) * 1048576 / (4096 * 4096 - 2048 * 2048)
    printf "big: peak %s MiB at 2048^2, %s MiB at 4096^2: %.2f bytes a pixel\n", small, large, per
    if (per > 8) { print "FAIL: big: --stats keeps more than the image per pixel"; exit 1 } }' || status=1
exit $status
