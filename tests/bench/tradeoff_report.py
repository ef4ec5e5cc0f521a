#!/usr/bin/env python3
"""The report of tests/bench/tradeoff.sh: reads its raw.tsv (one run per line:
scene, build, setting, run, render_s, rays, image), compares every image with
its scene's reference and writes tradeoff.md and tradeoff.svg. Standard
library only; tested by tests/bench/test_tradeoff_report.py (bench.tradeoff_report).

usage: tradeoff_report.py RAW OUT_DIR REF_SPP THREADS RUNS"""
import math
import os
import struct
import sys


def read_bmp(path):
    """(width, height, rows of B G R bytes bottom-up) of a 24-bit BMP."""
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
    return width, height, [data[offset + y * stride:offset + y * stride + 3 * width] for y in range(height)]


def compare(path, ref_path):
    """Sum of squared channel errors, channel count, max error, pixels off by > 2, pixels."""
    w, h, a = read_bmp(path)
    w2, h2, b = read_bmp(ref_path)
    if (w, h) != (w2, h2):
        raise ValueError(f"{path}: {w}x{h}, reference {w2}x{h2}")
    squares, worst, over = 0, 0, 0
    for ra, rb in zip(a, b):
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


def rmse(squares, channels):
    return math.sqrt(squares / channels) if channels else float("nan")


LABEL = {"build": "double", "build-float": "float"}


def setting_key(setting):
    """Uniform spp in ascending order, then adaptive thresholds descending."""
    kind, value = setting.split()
    return (0, float(value)) if kind == "spp" else (1, -float(value))


def setting_name(build, setting):
    kind, value = setting.split()
    return f"{build} spp {value}" if kind == "spp" else f"{build} adaptive t={value}"


def read_rows(raw, out):
    """One row per (scene, build, setting): the median time and rays, and the error."""
    runs = {}
    order = []
    with open(raw) as f:
        for line in f:
            scene, build, setting, _, t, rays, image = line.rstrip("\n").split("\t")
            key = (scene, build, setting)
            if key not in runs:
                runs[key] = ([], [], image)
                order.append(key)
            runs[key][0].append(float(t))
            runs[key][1].append(float(rays))
    rows = []
    for scene, build, setting in order:
        times, rays, image = runs[(scene, build, setting)]
        ref = os.path.join(out, "images", f"{scene}.reference.bmp")
        squares, channels, worst, over, pixels = compare(image, ref)
        rows.append(dict(scene=scene, build=LABEL[build], setting=setting, time=median(times), rays=median(rays),
                         squares=squares, channels=channels, worst=worst, over=over, pixels=pixels))
    return rows


def pooled(rows):
    """Per (build, setting) over all scenes: time and rays summed, RMSE pooled."""
    settings = {}
    for r in rows:
        s = settings.setdefault((r["build"], r["setting"]),
                                dict(time=0, rays=0, squares=0, channels=0, worst=0, over=0, pixels=0, scenes=0))
        for k in ("time", "rays", "squares", "channels", "over", "pixels"):
            s[k] += r[k]
        s["worst"] = max(s["worst"], r["worst"])
        s["scenes"] += 1
    return sorted(settings.items(), key=lambda kv: (kv[0][0], setting_key(kv[0][1])))


def table(rows, ref_spp, threads, runs):
    lines = [f"Render time (median of {runs} runs of `--stats` render_s, {threads} threads), rays cast (`--stats` "
             f"rays) and error against a double `--spp {ref_spp}` reference, in levels (0-255): RMSE over all "
             f"channels, the largest channel error, the share of pixels with a channel off by more than 2.", "",
             "| scene | setting | render s | rays/pixel | RMSE | max | > 2 levels |", "|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {setting_name(r['build'], r['setting'])} | {r['time']:.4f} | "
                     f"{r['rays'] / r['pixels']:.2f} | {rmse(r['squares'], r['channels']):.3f} | {r['worst']} | "
                     f"{100 * r['over'] / r['pixels']:.2f}% |")
    lines += ["", "All scenes together (time and rays: sums of the medians; RMSE pooled over every channel of every "
              "scene):", "", "| setting | scenes | render s | rays/pixel | RMSE | max | > 2 levels |",
              "|---|---:|---:|---:|---:|---:|---:|"]
    for (build, setting), s in pooled(rows):
        lines.append(f"| {setting_name(build, setting)} | {s['scenes']} | {s['time']:.4f} | "
                     f"{s['rays'] / s['pixels']:.2f} | {rmse(s['squares'], s['channels']):.3f} | {s['worst']} | "
                     f"{100 * s['over'] / s['pixels']:.2f}% |")
    return "\n".join(lines) + "\n"


COLOURS = {"double spp": "#1f77b4", "float spp": "#ff7f0e", "double adaptive": "#2ca02c"}


def series(points):
    """The plotted curves: (name, [(time, rmse, label)]) by build and kind of setting."""
    curves = {}
    for build, setting, t, e in points:
        kind, value = setting.split()
        name = f"{build} {'spp' if kind == 'spp' else 'adaptive'}"
        curves.setdefault(name, []).append((t, e, f"{build} spp {value}" if kind == "spp" else f"t={value}"))
    return [(name, sorted(curves[name])) for name in COLOURS if name in curves]


def ticks(lo, hi):
    """The log-scale grid from decade lo to decade hi: (log10 value, whether a decade)."""
    for d in range(lo, hi + 1):
        for m in range(1, 10):
            v = d + math.log10(m)
            if v > hi:
                break
            yield v, m == 1


def svg(rows, ref_spp, threads):
    """Time against pooled RMSE, log-log, one point per setting."""
    W, H, left, right, top, bottom = 720, 480, 80, 30, 40, 60
    points = [(b, st, s["time"], rmse(s["squares"], s["channels"])) for (b, st), s in pooled(rows)]
    finite = [p for p in points if p[2] > 0 and p[3] > 0]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
           f'font-family="sans-serif" font-size="12">', f'<rect width="{W}" height="{H}" fill="white"/>']
    if not finite:
        out.append('<text x="20" y="40">no point with positive time and RMSE to plot</text>')
        return "\n".join(out + ["</svg>"]) + "\n"
    lx = [math.log10(p[2]) for p in finite]
    ly = [math.log10(p[3]) for p in finite]
    x0, x1 = math.floor(min(lx)), math.ceil(max(lx))
    y0, y1 = math.floor(min(ly)), math.ceil(max(ly))
    x1 += x1 == x0
    y1 += y1 == y0
    px = lambda v: left + (v - x0) / (x1 - x0) * (W - left - right)
    py = lambda v: H - bottom - (v - y0) / (y1 - y0) * (H - top - bottom)
    out.append(f'<rect x="{left}" y="{top}" width="{W - left - right}" height="{H - top - bottom}" '
               f'fill="none" stroke="black"/>')
    for v, major in ticks(x0, x1):
        out.append(f'<line x1="{px(v):.1f}" y1="{top}" x2="{px(v):.1f}" y2="{H - bottom}" '
                   f'stroke="{"#bbb" if major else "#eee"}"/>')
        if major:
            out.append(f'<text x="{px(v):.1f}" y="{H - bottom + 18}" text-anchor="middle">1e{round(v)}</text>')
    for v, major in ticks(y0, y1):
        out.append(f'<line x1="{left}" y1="{py(v):.1f}" x2="{W - right}" y2="{py(v):.1f}" '
                   f'stroke="{"#bbb" if major else "#eee"}"/>')
        if major:
            out.append(f'<text x="{left - 8}" y="{py(v) + 4:.1f}" text-anchor="end">1e{round(v)}</text>')
    scenes = len(set(r["scene"] for r in rows))
    out.append(f'<text x="{(left + W - right) / 2}" y="{H - 15}" text-anchor="middle">render time, s '
               f'(sum over {scenes} scenes, {threads} threads)</text>')
    out.append(f'<text transform="translate(20 {(top + H - bottom) / 2}) rotate(-90)" text-anchor="middle">'
               f'RMSE vs double spp {ref_spp}, levels</text>')
    out.append(f'<text x="{left}" y="{top - 15}">raycast: samples per pixel, adaptive sampling and precision '
               f'(log-log)</text>')
    curves = series(finite)
    for index, (name, pts) in enumerate(curves):
        colour = COLOURS[name]
        if len(pts) > 1:
            path = " ".join(f"{px(math.log10(t)):.1f},{py(math.log10(e)):.1f}" for t, e, _ in pts)
            out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-opacity="0.4"/>')
        # labels alternate above and below their points: the curves often coincide
        dy = -8 if index % 2 == 0 else 18
        for t, e, text in pts:
            x, y = px(math.log10(t)), py(math.log10(e))
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="5" fill="{colour}"/>')
            if x + 8 + 7 * len(text) > W - right:  # near the right edge: label to the left
                out.append(f'<text x="{x - 8:.1f}" y="{y + dy:.1f}" text-anchor="end" fill="{colour}">{text}</text>')
            else:
                out.append(f'<text x="{x + 8:.1f}" y="{y + dy:.1f}" fill="{colour}">{text}</text>')
        y = top + 18 + 18 * index
        out.append(f'<circle cx="{W - right - 130}" cy="{y - 4}" r="5" fill="{colour}"/>')
        out.append(f'<text x="{W - right - 120}" y="{y}">{name}</text>')
    return "\n".join(out + ["</svg>"]) + "\n"


def main(argv):
    raw, out, ref_spp, threads, runs = argv[1], argv[2], int(argv[3]), argv[4], argv[5]
    rows = read_rows(raw, out)
    text = table(rows, ref_spp, threads, runs)
    with open(os.path.join(out, "tradeoff.md"), "w") as f:
        f.write(text)
    print(text)
    with open(os.path.join(out, "tradeoff.svg"), "w") as f:
        f.write(svg(rows, ref_spp, threads))
    print(f"written: {out}/tradeoff.md, {out}/tradeoff.svg")


if __name__ == "__main__":
    main(sys.argv)
