"""--crop X0 Y0 X1 Y1 renders exactly that rectangle of the full render (x from
the left, y from the bottom row, X1 and Y1 excluded): for 1x1 crops at the
corners, whole edge rows and columns and random rectangles, with --spp, --size,
--normals and --depth (with NEAR FAR, and with the default range, which a crop
takes from the whole frame), every byte equals the full image's.

usage: crop.py RAYCAST SCENE WORKDIR"""
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import Bmp, report  # noqa: E402

# Each with the --depth range it is run with (none: the default range).
OPTION_SETS = [
    (["--size", "61", "47"], ["2", "30"]),
    (["--size", "40", "37", "--spp", "5", "--seed", "2"], []),
    (["--size", "33", "20", "--spp", "4"], ["2", "30"]),
]
RANDOM_RECTS = 3


def render(raycast, scene, out, options, depth_range, crop, aux):
    args = [raycast, "--quiet", "--threads", "2", scene, out] + options
    args += ["--normals", aux + ".normals.bmp", "--depth", aux + ".depth.bmp"] + depth_range
    if crop:
        args += ["--crop"] + [str(v) for v in crop]
    subprocess.run(args, check=True)
    return [Bmp(path) for path in (out, aux + ".normals.bmp", aux + ".depth.bmp")]


def rects(width, height, rng):
    yield (0, 0, 1, 1)
    yield (width - 1, height - 1, width, height)
    yield (0, height - 1, width, height)  # the top row
    yield (width - 1, 0, width, height)  # the right column
    for _ in range(RANDOM_RECTS):
        x0, y0 = rng.randrange(width), rng.randrange(height)
        yield (x0, y0, rng.randrange(x0 + 1, width + 1), rng.randrange(y0 + 1, height + 1))


def main():
    raycast, scene, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    rng = random.Random(os.path.basename(scene))
    failures, checked = [], 0
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for options, depth_range in OPTION_SETS:
            full = render(raycast, scene, os.path.join(tmp, "full.bmp"), options, depth_range, None,
                          os.path.join(tmp, "full"))
            width, height = full[0].width, full[0].height
            for rect in rects(width, height, rng):
                x0, y0, x1, y1 = rect
                crop = render(raycast, scene, os.path.join(tmp, "crop.bmp"), options, depth_range, rect,
                              os.path.join(tmp, "crop"))
                checked += 1
                for kind, whole, part in zip(("image", "normals", "depth"), full, crop):
                    if (part.width, part.height) != (x1 - x0, y1 - y0):
                        failures.append("%s %s: %s is %dx%d" % (options, rect, kind, part.width, part.height))
                        continue
                    wrong = [(x, y) for y in range(y0, y1) for x in range(x0, x1)
                             if part.rgb(x - x0, y - y0) != whole.rgb(x, y)]
                    if wrong:
                        failures.append("%s --crop %s: %s differs at %d pixels, first %s" %
                                        (options, rect, kind, len(wrong), wrong[0]))
    return report(failures, "%d crops checked" % checked)


if __name__ == "__main__":
    sys.exit(main())
