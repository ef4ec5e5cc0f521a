"""`raycast diff A B --list N` lists exactly the pixels that differ, the
largest channel difference first, ties top row first then left to right,
as X Y from the bottom row with the row from the top and both values.

usage: diff_list.py RAYCAST SCENE WORKDIR"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import Bmp, report  # noqa: E402

# (x, y from the bottom, channel, change in levels): two ties (9 and 3), edges included.
CHANGES = [(5, 7, 0, 3), (0, 0, 2, 9), (12, 30, 1, -9), (7, 7, 1, 3), (39, 29, 0, 1), (20, 3, 2, -40)]


def expected_lines(a, changes, height):
    pixels = []
    for x, y, channel, delta in changes:
        before = a.rgb(x, y)
        after = list(before)
        after[channel] = min(255, max(0, before[channel] + delta))
        pixels.append((abs(after[channel] - before[channel]), height - 1 - y, x, y, before, tuple(after)))
    pixels.sort(key=lambda p: (-p[0], p[1], p[2]))
    return ["%d %d (row %d from the top) A %d %d %d B %d %d %d difference %d" %
            ((x, y, row) + before + after + (d,)) for d, row, x, y, before, after in pixels]


def main():
    raycast, scene, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    failures = []
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        a_path, b_path = os.path.join(tmp, "a.bmp"), os.path.join(tmp, "b.bmp")
        subprocess.run([raycast, "--quiet", "--size", "40", "31", scene, a_path], check=True)
        a = Bmp(a_path)
        data = bytearray(a.data)
        for x, y, channel, delta in CHANGES:
            p = a.offset + y * a.row + 3 * x + (2 - channel)  # BGR on disk
            data[p] = min(255, max(0, data[p] + delta))
        with open(b_path, "wb") as f:
            f.write(data)
        want = expected_lines(a, CHANGES, a.height)
        for n in (1, 4, len(CHANGES), 100):
            out = subprocess.run([raycast, "diff", a_path, b_path, "--list", str(n)], capture_output=True, text=True)
            got = [line for line in out.stdout.splitlines() if "from the top" in line]
            if got != want[:n]:
                failures.append("--list %d gave\n  %s\nnot\n  %s" % (n, "\n  ".join(got), "\n  ".join(want[:n])))
        same = subprocess.run([raycast, "diff", a_path, a_path, "--list", "5"], capture_output=True, text=True)
        if "from the top" in same.stdout or same.returncode != 0:
            failures.append("an image against itself lists pixels or fails: %r" % same.stdout)
    return report(failures, "diff --list checked")


if __name__ == "__main__":
    sys.exit(main())
