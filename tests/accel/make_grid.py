"""Writes an OBJ grid of N x N quads (two triangles each) over [-1, 1]^2 in
x and z, slightly bumped in y: shared edges and vertices everywhere.
Usage: make_grid.py OUT N"""
import math
import sys

out, n = sys.argv[1], int(sys.argv[2])
with open(out, "w") as f:
    for i in range(n + 1):
        for j in range(n + 1):
            f.write(f"v {i / n * 2 - 1!r} {0.02 * math.sin(i * 0.7) * math.cos(j * 0.5)!r} {j / n * 2 - 1!r}\n")
    for i in range(n):
        for j in range(n):
            a, b = i * (n + 1) + j + 1, (i + 1) * (n + 1) + j + 1
            f.write(f"f {a} {b} {a + 1}\nf {b} {b + 1} {a + 1}\n")
