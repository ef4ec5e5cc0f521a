#!/usr/bin/env python3
"""Compares the two mesh-tree builds (--accel bvh: SAH, --accel lbvh: Morton)
phase by phase. A measuring script, not a test.

usage: tests/bench/accel_compare.py RAYCAST RUNS SCENE [SCENE ...] [-- EXTRA ARGS]

Each SCENE is run RUNS times with each build, alternating (bvh, lbvh, bvh, ...),
as `RAYCAST --stats --quiet --threads 2 --accel A [EXTRA] SCENE OUT.bmp` (OUT in
a temporary folder, removed after); a scene's meshes are looked up beside it.
Prints a Markdown table of the medians of build_s, render_s and total_s for
each build and their ratios (lbvh / bvh)."""
import statistics
import subprocess
import sys
import tempfile

KEYS = ("build_s", "render_s", "total_s")


def run(raycast, accel, scene, extra, out):
    cmd = [raycast, "--stats", "--quiet", "--threads", "2", "--accel", accel, *extra, scene, out]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    figures = {}
    for line in (done.stdout + done.stderr).splitlines():
        key, _, value = line.partition(":")
        if key.strip() in KEYS:
            figures[key.strip()] = float(value)
    return figures


def main(argv):
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    if len(argv) < 4:
        sys.exit(__doc__)
    raycast, runs, scenes = argv[1], int(argv[2]), argv[3:]
    print("| scene | SAH build | SAH render | SAH total | Morton build | Morton render | Morton total |"
          " build ratio | render ratio | total ratio |")
    print("|---|" + "---:|" * 9)
    with tempfile.TemporaryDirectory() as work:
        for scene in scenes:
            got = {"bvh": {k: [] for k in KEYS}, "lbvh": {k: [] for k in KEYS}}
            for _ in range(runs):
                for accel in ("bvh", "lbvh"):
                    figures = run(raycast, accel, scene, extra, f"{work}/out.bmp")
                    for k in KEYS:
                        got[accel][k].append(figures[k])
            med = {a: {k: statistics.median(v) for k, v in got[a].items()} for a in got}
            cells = [f"{med[a][k]:.3f}" for a in ("bvh", "lbvh") for k in KEYS]
            ratios = [f"{med['lbvh'][k] / med['bvh'][k]:.2f}" for k in KEYS]
            name = scene.rsplit("/", 1)[-1]
            print(f"| {name} | " + " | ".join(cells + ratios) + " |", flush=True)


if __name__ == "__main__":
    main(sys.argv)
