#!/usr/bin/env bash
# tests/bench/tradeoff.sh - the speed/accuracy trade of samples per pixel and
# of the scalar type: for every scene and every setting (--spp 1, 4, 16, 64 in
# the double build and in the float build), the render time and the error
# against a reference rendered in double with --spp 256. A measuring script,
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
    keeping the median of the runs' render_s (--stats), and compares the image
    with the reference: RMSE in levels (over all channels), the largest channel
    error, and the share of pixels with a channel off by more than 2 levels.
Prints a Markdown table (also written to build/tradeoff/tradeoff.md) and draws
time against RMSE, log-log, one point per setting (build, spp) over all scenes,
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
  --ref-spp N        the reference's samples per pixel (default 256)
  --no-build         use build/raycast and build-float/raycast as they are
  -h, --help         this help

environment: SHARED_DIR (default PROJECT/../shared), only read.
Exit status: 0 when everything was measured, 1 when some run failed (the table
is written all the same), 2 on bad usage or when a build fails.
EOF
}

project=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
shared=${SHARED_DIR:-$project/../shared}
quick=0 runs=3 threads=2 spp_list="1 4 16 64" ref_spp=256 build=1 spp_given=0 ref_given=0
while (($#)); do
    case $1 in
        --quick) quick=1 ;;
        --runs) runs=${2:?--runs needs a value}; shift ;;
        --threads) threads=${2:?--threads needs a value}; shift ;;
        --spp) spp_list=${2:?--spp needs a value}; spp_given=1; shift ;;
        --ref-spp) ref_spp=${2:?--ref-spp needs a value}; ref_given=1; shift ;;
        --no-build) build=0 ;;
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

out=$project/build/tradeoff
mkdir -p "$out/images" "$out/logs"

if ((build)); then
    echo "== building build/ (double) and build-float/ (float), Release" >&2
    { cmake -S "$project" -B "$project/build" -DCMAKE_BUILD_TYPE=Release &&
      cmake --build "$project/build" -j2 --target raycast &&
      cmake -S "$project" -B "$project/build-float" -DCMAKE_BUILD_TYPE=Release -DRAYCAST_REAL=float &&
      cmake --build "$project/build-float" -j2 --target raycast; } >"$out/logs/build.log" 2>&1 ||
        { echo "tradeoff.sh: build failed, see $out/logs/build.log" >&2; exit 2; }
fi
for b in build build-float; do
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

# Every run's figures, one per line: scene build spp run render_s image
raw=$out/raw.tsv
: >"$raw"
failed=0

# run NAME BUILD SPP RUN SCENE -> appends to raw.tsv (obj_file paths resolve
# beside the scene file, so scenes run from where they are)
run() {
    local name=$1 b=$2 spp=$3 k=$4 scene=$5
    local image=$out/images/$name.$b.spp$spp.bmp log=$out/logs/$name.$b.spp$spp.run$k.log
    if "$project/$b/raycast" --spp "$spp" --threads "$threads" --stats --quiet "$scene" "$image" 2>"$log"; then
        local t
        t=$(sed -n 's/^render_s: //p' "$log")
        printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$b" "$spp" "$k" "$t" "$image" >>"$raw"
    else
        echo "tradeoff.sh: run failed: $b --spp $spp $scene (see $log)" >&2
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
            run "$name" build "$spp" "$k" "$scene"
            run "$name" build-float "$spp" "$k" "$scene"
        done
        echo "   --spp $spp done" >&2
    done
done

python3 - "$raw" "$out" "$ref_spp" "$threads" "$runs" <<'PYEOF'
import math
import os
import struct
import sys

raw, out, ref_spp, threads, runs = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]


def read_bmp(path):
    """(width, height, bytes of B G R rows bottom-up, row stride) of a 24-bit BMP."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:2] != b"BM":
        raise ValueError(f"{path}: not a BMP")
    offset = struct.unpack_from("<I", data, 10)[0]
    width, height = struct.unpack_from("<ii", data, 18)
    bpp = struct.unpack_from("<H", data, 28)[0]
    if bpp != 24 or height <= 0:
        raise ValueError(f"{path}: only bottom-up 24-bit BMPs are read here")
    stride = (3 * width + 3) // 4 * 4
    return width, height, data[offset:offset + stride * height], stride


def compare(path, ref_path):
    """Sum of squared channel errors, channel count, max error, pixels off by > 2."""
    w, h, a, sa = read_bmp(path)
    w2, h2, b, sb = read_bmp(ref_path)
    if (w, h) != (w2, h2):
        raise ValueError(f"{path}: {w}x{h}, reference {w2}x{h2}")
    squares, worst, over = 0, 0, 0
    for y in range(h):
        ra = a[y * sa:y * sa + 3 * w]
        rb = b[y * sb:y * sb + 3 * w]
        for x in range(0, 3 * w, 3):
            d0, d1, d2 = abs(ra[x] - rb[x]), abs(ra[x + 1] - rb[x + 1]), abs(ra[x + 2] - rb[x + 2])
            squares += d0 * d0 + d1 * d1 + d2 * d2
            m = max(d0, d1, d2)
            worst = max(worst, m)
            over += m > 2
    return squares, 3 * w * h, worst, over, w * h


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2


runs_by_setting = {}
order = []
with open(raw) as f:
    for line in f:
        scene, build, spp, k, t, image = line.rstrip("\n").split("\t")
        key = (scene, build, int(spp))
        if key not in runs_by_setting:
            runs_by_setting[key] = ([], image)
            order.append(key)
        runs_by_setting[key][0].append(float(t))

label = {"build": "double", "build-float": "float"}
rows = []
for key in order:
    scene, build, spp = key
    times, image = runs_by_setting[key]
    ref = os.path.join(out, "images", f"{scene}.reference.bmp")
    squares, channels, worst, over, pixels = compare(image, ref)
    rows.append(dict(scene=scene, build=label[build], spp=spp, time=median(times), n=len(times),
                     squares=squares, channels=channels, worst=worst, over=over, pixels=pixels))


def rmse(squares, channels):
    return math.sqrt(squares / channels) if channels else float("nan")


lines = [f"Render time (median of {runs} runs of `--stats` render_s, {threads} threads) and error against "
         f"a double `--spp {ref_spp}` reference, in levels (0-255): RMSE over all channels, the largest "
         f"channel error, the share of pixels with a channel off by more than 2.", "",
         "| scene | build | spp | render s | RMSE | max | > 2 levels |", "|---|---|---:|---:|---:|---:|---:|"]
for r in rows:
    lines.append(f"| {r['scene']} | {r['build']} | {r['spp']} | {r['time']:.4f} | "
                 f"{rmse(r['squares'], r['channels']):.3f} | {r['worst']} | {100 * r['over'] / r['pixels']:.2f}% |")

# One point per setting (build, spp), over all scenes: total time, pooled RMSE.
settings = {}
for r in rows:
    s = settings.setdefault((r["build"], r["spp"]), dict(time=0, squares=0, channels=0, worst=0, over=0,
                                                       pixels=0, scenes=0))
    for k in ("time", "squares", "channels", "over", "pixels"):
        s[k] += r[k]
    s["worst"] = max(s["worst"], r["worst"])
    s["scenes"] += 1
lines += ["", "All scenes together (time: sum of the medians; RMSE pooled over every channel of every scene):",
          "", "| build | spp | scenes | render s | RMSE | max | > 2 levels |", "|---|---:|---:|---:|---:|---:|---:|"]
points = []
for (build, spp), s in sorted(settings.items(), key=lambda kv: (kv[0][0], kv[0][1])):
    e = rmse(s["squares"], s["channels"])
    points.append((build, spp, s["time"], e))
    lines.append(f"| {build} | {spp} | {s['scenes']} | {s['time']:.4f} | {e:.3f} | {s['worst']} | "
                 f"{100 * s['over'] / s['pixels']:.2f}% |")
table = "\n".join(lines) + "\n"
with open(os.path.join(out, "tradeoff.md"), "w") as f:
    f.write(table)
print(table)

# The plot: log-log, time on x, RMSE on y, drawn here as SVG text.
W, H, left, right, top, bottom = 720, 480, 80, 30, 40, 60
colours = {"double": "#1f77b4", "float": "#ff7f0e"}
finite = [(b, s, t, e) for b, s, t, e in points if t > 0 and e > 0]
svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
       f'font-family="sans-serif" font-size="12">', f'<rect width="{W}" height="{H}" fill="white"/>']
if finite:
    lx = [math.log10(t) for _, _, t, _ in finite]
    ly = [math.log10(e) for _, _, _, e in finite]
    x0, x1 = math.floor(min(lx)), math.ceil(max(lx))
    y0, y1 = math.floor(min(ly)), math.ceil(max(ly))
    x1 += x1 == x0
    y1 += y1 == y0
    px = lambda v: left + (v - x0) / (x1 - x0) * (W - left - right)
    py = lambda v: H - bottom - (v - y0) / (y1 - y0) * (H - top - bottom)
    svg.append(f'<rect x="{left}" y="{top}" width="{W - left - right}" height="{H - top - bottom}" '
               f'fill="none" stroke="black"/>')
    for d in range(x0, x1 + 1):
        for m in range(1, 10):
            v = d + math.log10(m)
            if v > x1:
                break
            x = px(v)
            svg.append(f'<line x1="{x:.1f}" y1="{top}" x2="{x:.1f}" y2="{H - bottom}" '
                       f'stroke="{"#bbb" if m == 1 else "#eee"}"/>')
        svg.append(f'<text x="{px(d):.1f}" y="{H - bottom + 18}" text-anchor="middle">1e{d}</text>')
    for d in range(y0, y1 + 1):
        for m in range(1, 10):
            v = d + math.log10(m)
            if v > y1:
                break
            y = py(v)
            svg.append(f'<line x1="{left}" y1="{y:.1f}" x2="{W - right}" y2="{y:.1f}" '
                       f'stroke="{"#bbb" if m == 1 else "#eee"}"/>')
        svg.append(f'<text x="{left - 8}" y="{py(d) + 4:.1f}" text-anchor="end">1e{d}</text>')
    svg.append(f'<text x="{(left + W - right) / 2}" y="{H - 15}" text-anchor="middle">render time, s '
               f'(sum over {len(set(r["scene"] for r in rows))} scenes, {threads} threads)</text>')
    svg.append(f'<text transform="translate(20 {(top + H - bottom) / 2}) rotate(-90)" text-anchor="middle">'
               f'RMSE vs double spp {ref_spp}, levels</text>')
    svg.append(f'<text x="{left}" y="{top - 15}">raycast: samples per pixel and precision (log-log)</text>')
    for build in ("double", "float"):
        pts = sorted((t, e, s) for b, s, t, e in finite if b == build)
        if len(pts) > 1:
            path = " ".join(f"{px(math.log10(t)):.1f},{py(math.log10(e)):.1f}" for t, e, _ in pts)
            svg.append(f'<polyline points="{path}" fill="none" stroke="{colours[build]}" stroke-opacity="0.4"/>')
        for t, e, s in pts:
            x, y = px(math.log10(t)), py(math.log10(e))
            svg.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="5" fill="{colours[build]}"/>')
            # double labels above their points, float labels below: they often coincide
            dy = -8 if build == "double" else 18
            text = f"{build} spp {s}"
            if x + 8 + 7 * len(text) > W - right:  # near the right edge: label to the left
                svg.append(f'<text x="{x - 8:.1f}" y="{y + dy:.1f}" text-anchor="end" '
                           f'fill="{colours[build]}">{text}</text>')
            else:
                svg.append(f'<text x="{x + 8:.1f}" y="{y + dy:.1f}" fill="{colours[build]}">{text}</text>')
    for k, build in enumerate(("double", "float")):
        y = top + 18 + 18 * k
        svg.append(f'<circle cx="{W - right - 90}" cy="{y - 4}" r="5" fill="{colours[build]}"/>')
        svg.append(f'<text x="{W - right - 80}" y="{y}">{build}</text>')
else:
    svg.append('<text x="20" y="40">no point with positive time and RMSE to plot</text>')
svg.append("</svg>")
with open(os.path.join(out, "tradeoff.svg"), "w") as f:
    f.write("\n".join(svg) + "\n")
print(f"written: {out}/tradeoff.md, {out}/tradeoff.svg")
PYEOF
exit $failed
