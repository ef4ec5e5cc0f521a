"""What the explain, diff --list and --crop tests share: reading the BMPs raycast writes."""
import struct


class Bmp:
    def __init__(self, path):
        with open(path, "rb") as f:
            data = f.read()
        if data[:2] != b"BM":
            raise ValueError(path + ": not a BMP")
        self.offset = struct.unpack_from("<I", data, 10)[0]
        self.width, height = struct.unpack_from("<ii", data, 18)
        self.bottom_up = height > 0
        self.height = abs(height)
        self.row = (3 * self.width + 3) // 4 * 4
        self.data = data

    def rgb(self, x, y):
        row = y if self.bottom_up else self.height - 1 - y
        p = self.offset + row * self.row + 3 * x
        b, g, r = self.data[p:p + 3]
        return (r, g, b)

    def rows(self):
        """All pixels as a list of rows, bottom row first, each a list of RGB tuples."""
        return [[self.rgb(x, y) for x in range(self.width)] for y in range(self.height)]


def report(failures, summary):
    """Prints the failures and a summary line; the exit status."""
    for failure in failures:
        print(failure)
    print("%s, %d failures" % (summary, len(failures)))
    return 1 if failures else 0
