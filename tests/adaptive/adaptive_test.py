#!/usr/bin/env python3
"""--adaptive (tests/adaptive): the same bytes for any threads, tiles and crops;
thin features that first samples miss are found and converge; a flat scene takes
the minimum everywhere; the samples map agrees with --stats; misuse is refused.

usage: adaptive_test.py CASE RAYCAST WORKDIR   (CASE: one of CASES below)"""
import os
import shutil
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TESTCASES = os.path.join(HERE, "..", "..", "testcases")
THIN = os.path.join(HERE, "thin_feature.txt")
FLAT = os.path.join(HERE, "flat.txt")


def read_bmp(path):
    """(width, height, rows of B G R bytes, row 0 the bottom) of a 24-bit BMP."""
    with open(path, "rb") as f:
        data = f.read()
    offset = struct.unpack_from("<I", data, 10)[0]
    width, height = struct.unpack_from("<ii", data, 18)
    stride = (3 * width + 3) // 4 * 4
    return width, height, [data[offset + y * stride:offset + y * stride + 3 * width] for y in range(height)]


class Run:
    def __init__(self, raycast, work):
        self.raycast, self.work = raycast, work

    def path(self, name):
        return os.path.join(self.work, name)

    def __call__(self, *args, expect=0):
        """Runs raycast with args; returns its --stats as a dict (when given)."""
        r = subprocess.run([self.raycast, "--quiet", *args], capture_output=True, text=True)
        if r.returncode != expect:
            raise AssertionError(f"raycast {' '.join(args)}: exit {r.returncode}, expected {expect}: {r.stderr}")
        return dict(line.split(": ", 1) for line in r.stderr.splitlines() if ": " in line) if expect == 0 else r.stderr


def same_file(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def case_threads_tiles_crops(run):
    for scene in (THIN, os.path.join(TESTCASES, "scene06_bunny_1k.txt")):
        name = os.path.basename(scene)
        full = run.path(f"{name}.t1.bmp")
        run("--adaptive", "--threads", "1", scene, full)
        for t in (2, 7):
            other = run.path(f"{name}.t{t}.bmp")
            run("--adaptive", "--threads", str(t), scene, other)
            assert same_file(full, other), f"{name}: --threads {t} differs from --threads 1"
        brute = run.path(f"{name}.none.bmp")
        run("--adaptive", "--accel", "none", scene, brute)
        assert same_file(full, brute), f"{name}: --accel none differs from the BVH"
        for n in (3, 5):
            tiles = [run.path(f"{name}.{k}of{n}.tile") for k in range(n)]
            for k, tile in enumerate(tiles):
                run("--adaptive", "--threads", "2", "--tile", f"{k}/{n}", scene, tile)
            merged = run.path(f"{name}.merged{n}.bmp")
            subprocess.run([run.raycast, "merge", merged, *tiles], check=True)
            assert same_file(full, merged), f"{name}: {n} tiles merged differ from the whole render"
        # tiles of other adaptive settings are not one render
        other = run.path(f"{name}.other.tile")
        run("--adaptive", "--threshold", "1", "--tile", "2/3", scene, other)
        r = subprocess.run([run.raycast, "merge", run.path("mixed.bmp"), run.path(f"{name}.0of3.tile"),
                            run.path(f"{name}.1of3.tile"), other], capture_output=True, text=True)
        assert r.returncode == 3 and "settings" in r.stderr, (r.returncode, r.stderr)
        w, h, rows = read_bmp(full)
        crop = run.path(f"{name}.crop.bmp")
        x0, y0, x1, y1 = 5, 7, w - 9, h - 3
        run("--adaptive", "--crop", str(x0), str(y0), str(x1), str(y1), scene, crop)
        cw, ch, crows = read_bmp(crop)
        assert (cw, ch) == (x1 - x0, y1 - y0)
        for y in range(ch):
            assert crows[y] == rows[y0 + y][3 * x0:3 * x1], f"{name}: crop row {y} differs from the whole render"
        # a seed changes the samples, so the image
        seeded = run.path(f"{name}.seed.bmp")
        run("--adaptive", "--seed", "5", scene, seeded)
        assert not same_file(full, seeded), f"{name}: --seed 5 gave the same image as --seed 0"


def levels(rows, x, y):
    return rows[y][3 * x:3 * x + 3]


def differs(a, b, x, y):
    return max(abs(p - q) for p, q in zip(levels(a, x, y), levels(b, x, y)))


def case_thin_feature(run):
    # A sliver a fifth of a pixel wide: 64 samples leave a pixel of it about 10
    # levels off (a sample is 4 levels), so convergence is asked of 1024, at
    # the default threshold.
    threshold, most = 0.5, 1024
    first = run.path("thin.first.bmp")
    run("--adaptive", "--max-spp", "4", THIN, first)  # only the first samples
    ref = run.path("thin.ref.bmp")
    run("--spp", "256", THIN, ref)
    out, samples = run.path("thin.bmp"), run.path("thin.samples.bmp")
    stats = run("--adaptive", "--threshold", str(threshold), "--max-spp", str(most), "--samples-map", samples,
                "--stats", THIN, out)
    w, h, f = read_bmp(first)
    _, _, r = read_bmp(ref)
    _, _, a = read_bmp(out)
    _, _, m = read_bmp(samples)
    pixels = [(x, y) for y in range(h) for x in range(w)]
    missed = [(x, y) for x, y in pixels if differs(f, r, x, y) > 8]
    # The ones a neighbour's first samples saw something different in: the
    # pixels --adaptive can know to refine. (A pixel whose neighbours' first
    # samples all missed the feature too stays at the minimum, as it would
    # under uniform sampling at that count.)
    seen = [(x, y) for x, y in missed
            if any(0 <= x + dx < w and 0 <= y + dy < h and
                   max(abs(p - q) for p, q in zip(levels(f, x, y), levels(f, x + dx, y + dy))) > 4
                   for dx in (-1, 0, 1) for dy in (-1, 0, 1))]
    assert len(seen) >= 40, f"the scene should have pixels whose first samples miss, found {len(seen)}"
    assert len(seen) >= 0.9 * len(missed), f"only {len(seen)} of {len(missed)} missed pixels are next to a seen one"
    unrefined = [(x, y) for x, y in seen if m[y][3 * x] == 0]
    assert not unrefined, f"{len(unrefined)} pixels far off after their first samples were not refined: {unrefined[:5]}"
    # The threshold bounds an estimate, not each pixel: the pixels stay within
    # twice it (rms), the worst within four times it and a level of rounding.
    errors = [differs(a, r, x, y) for x, y in seen]
    rms = (sum(e * e for e in errors) / len(errors)) ** 0.5
    assert rms <= 2 * threshold, f"refined pixels off the 256-spp reference by {rms:.2f} levels (rms)"
    assert max(errors) <= 4 * threshold + 1, f"a refined pixel is off the reference by {max(errors)} levels"
    # the rest of the image is black background or the spheres' flat middles: mostly the minimum
    at_min = sum(1 for x, y in pixels if m[y][3 * x] == 0)
    assert at_min > w * h // 2, f"only {at_min} of {w * h} pixels took the minimum"
    assert int(stats["spp_max"]) == most


def case_flat(run):
    out, samples = run.path("flat.bmp"), run.path("flat.samples.bmp")
    stats = run("--adaptive", "--samples-map", samples, "--stats", FLAT, out)
    w, h, m = read_bmp(samples)
    assert all(b == 0 for row in m for b in row), "a flat scene took more than the minimum somewhere"
    assert float(stats["spp_mean"]) == 4 and int(stats["spp_max"]) == 4, stats
    stats = run("--adaptive", "--min-spp", "2", "--max-spp", "16", "--stats", FLAT, out)
    assert float(stats["spp_mean"]) == 2 and int(stats["spp_max"]) == 2, stats


def case_samples_map_counts(run):
    for scene, low, high in ((THIN, 4, 64), (os.path.join(TESTCASES, "scene07_shine.txt"), 2, 32)):
        out, samples = run.path("counts.bmp"), run.path("counts.samples.bmp")
        stats = run("--adaptive", "--min-spp", str(low), "--max-spp", str(high), "--samples-map", samples, "--stats",
                    scene, out)
        w, h, m = read_bmp(samples)
        counts = [low + round(row[3 * x] * (high - low) / 255) for row in m for x in range(w)]
        assert all(row[3 * x] == row[3 * x + 1] == row[3 * x + 2] for row in m for x in range(w)), "map not grey"
        assert min(counts) >= low and max(counts) <= high
        assert max(counts) == int(stats["spp_max"]), (max(counts), stats["spp_max"])
        mean = sum(counts) / len(counts)
        assert abs(mean - float(stats["spp_mean"])) < 5e-5, (mean, stats["spp_mean"])
        # every sample is a ray; the neighbours' first samples around each block are cast again
        assert sum(counts) <= int(stats["rays"]) <= sum(counts) + 2 * low * (w + h) * (1 + w // 32 + h // 32), stats


def case_uniform_unchanged(run):
    # --spp keeps its own samples: the adaptive options change nothing of it
    for spp in ("1", "5", "16"):
        a, b = run.path(f"u{spp}.a.bmp"), run.path(f"u{spp}.b.bmp")
        stats = run("--spp", spp, "--stats", THIN, a)
        assert float(stats["spp_mean"]) == int(spp) and int(stats["spp_max"]) == int(spp), stats
        run("--spp", spp, "--threads", "3", THIN, b)
        assert same_file(a, b)


def case_explain_agrees(run):
    # explain --adaptive makes the render's decisions again: the same count
    # and the same bytes as the image, for pixels of every kind
    import json
    for scene, pixels in ((THIN, ((0, 0), (20, 14), (31, 31), (63, 63), (17, 41), (40, 22))),
                          (os.path.join(TESTCASES, "scene06_bunny_1k.txt"), ((100, 100), (60, 150), (199, 0)))):
        out, samples = run.path("explain.bmp"), run.path("explain.samples.bmp")
        run("--adaptive", "--threshold", "1", "--samples-map", samples, scene, out)
        w, h, image = read_bmp(out)
        _, _, m = read_bmp(samples)
        rounds = 0
        for x, y in pixels:
            r = subprocess.run([run.raycast, "explain", "--adaptive", "--threshold", "1", "--json", scene, str(x), str(y)],
                               capture_output=True, text=True, check=True)
            e = json.loads(r.stdout)
            count = 4 + round(m[y][3 * x] * 60 / 255)
            assert e["samples_per_pixel"] == count == e["adaptive"]["rounds"][-1]["samples"], (scene, x, y, count)
            assert e["bytes"] == list(image[y][3 * x:3 * x + 3])[::-1], (scene, x, y, e["bytes"])
            assert len(e["samples"]) == count
            rounds += len(e["adaptive"]["rounds"])
        assert rounds > len(pixels), "no pixel of the list was refined"


def case_refused(run):
    out = run.path("refused.bmp")
    for args, words in ((["--adaptive", "--spp", "8"], "--min-spp"),
                        (["--max-spp", "32"], "add --adaptive"),
                        (["--threshold", "1"], "add --adaptive"),
                        (["--min-spp", "2"], "add --adaptive"),
                        (["--samples-map", run.path("m.bmp")], "add --adaptive"),
                        (["--adaptive", "--min-spp", "16", "--max-spp", "8"], "more than --max-spp"),
                        (["--adaptive", "--threshold", "-1"], "--threshold"),
                        (["--adaptive", "--threshold", "nan"], "--threshold"),
                        (["--adaptive", "--max-spp", "0"], "--max-spp"),
                        (["--adaptive", "--tile", "0/2", "--samples-map", run.path("m.bmp")], "--samples-map"),
                        (["--adaptive", "--samples-map", out], "same file")):
        err = run(*args, FLAT, out, expect=2)
        assert words in err, f"{args}: '{words}' not in: {err}"
        assert "error" in err, err
        assert not os.path.exists(out), f"{args}: an output was written"
    r = subprocess.run([run.raycast, "explain", "--max-spp", "8", FLAT, "1", "1"], capture_output=True, text=True)
    assert r.returncode == 2 and "add --adaptive" in r.stderr, r.stderr


CASES = {name[5:]: f for name, f in globals().items() if name.startswith("case_")}

if __name__ == "__main__":
    case, raycast, work = sys.argv[1], sys.argv[2], sys.argv[3]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    try:
        CASES[case](Run(os.path.abspath(raycast), work))
    except AssertionError as e:
        print(f"FAIL: adaptive.{case}: {e}")
        sys.exit(1)
    shutil.rmtree(work)
    print(f"ok: adaptive.{case}")
