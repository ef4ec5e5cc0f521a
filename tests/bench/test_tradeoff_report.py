#!/usr/bin/env python3
"""tests/bench/tradeoff_report.py on hand-made images whose errors can be
checked by hand (CTest: bench.tradeoff_report). Standard library only."""
import os
import struct
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tradeoff_report  # noqa: E402


def write_bmp(path, width, height, pixels):
    """A bottom-up 24-bit BMP; pixels: (b, g, r) triples row by row from the bottom."""
    stride = (3 * width + 3) // 4 * 4
    rows = b"".join(bytes(v for p in pixels[y * width:(y + 1) * width] for v in p).ljust(stride, b"\0")
                    for y in range(height))
    header = struct.pack("<2sIHHI", b"BM", 54 + len(rows), 0, 0, 54)
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, len(rows), 2835, 2835, 0, 0)
    with open(path, "wb") as f:
        f.write(header + info + rows)


class TradeoffReport(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.out = self.dir.name
        images = os.path.join(self.out, "images")
        os.makedirs(images)
        grey = [(100, 100, 100)] * 4
        write_bmp(os.path.join(images, "a.reference.bmp"), 2, 2, grey)
        write_bmp(os.path.join(images, "b.reference.bmp"), 2, 2, grey)
        # a: spp 1 is off by 6 in one channel of one pixel: squares 36 over 12
        # channels, RMSE sqrt(3); the other settings are exact.
        write_bmp(os.path.join(images, "a.spp1.bmp"), 2, 2, [(106, 100, 100)] + grey[1:])
        write_bmp(os.path.join(images, "a.spp4.bmp"), 2, 2, grey)
        write_bmp(os.path.join(images, "a.t1.bmp"), 2, 2, grey)
        # b: adaptive is off by 2 in every channel of one pixel (not over 2)
        write_bmp(os.path.join(images, "b.spp1.bmp"), 2, 2, grey)
        write_bmp(os.path.join(images, "b.spp4.bmp"), 2, 2, grey)
        write_bmp(os.path.join(images, "b.t1.bmp"), 2, 2, [(102, 102, 102)] + grey[1:])
        raw = []
        for scene in "ab":
            for setting, image, times, rays in (("spp 1", "spp1", (0.3, 0.1, 0.2), (4, 4, 4)),
                                                ("spp 4", "spp4", (0.8, 0.9, 0.7), (16, 16, 16)),
                                                ("adaptive 1", "t1", (0.5, 0.4, 0.6), (10, 12, 14))):
                for k, (t, r) in enumerate(zip(times, rays), 1):
                    raw.append(f"{scene}\tbuild\t{setting}\t{k}\t{t}\t{r}\t{os.path.join(images, f'{scene}.{image}.bmp')}")
        self.raw = os.path.join(self.out, "raw.tsv")
        with open(self.raw, "w") as f:
            f.write("\n".join(raw) + "\n")

    def tearDown(self):
        self.dir.cleanup()

    def test_rows_have_median_time_rays_and_errors(self):
        rows = {(r["scene"], r["setting"]): r for r in tradeoff_report.read_rows(self.raw, self.out)}
        a1 = rows[("a", "spp 1")]
        self.assertEqual((a1["time"], a1["rays"], a1["squares"], a1["worst"], a1["over"]), (0.2, 4, 36, 6, 1))
        b = rows[("b", "adaptive 1")]
        self.assertEqual((b["time"], b["rays"], b["squares"], b["worst"], b["over"]), (0.5, 12, 12, 2, 0))

    def test_pooled_table_orders_settings_and_pools_errors(self):
        text = tradeoff_report.table(tradeoff_report.read_rows(self.raw, self.out), 256, 2, 3)
        pooled = text.split("All scenes together")[1]
        lines = [line for line in pooled.splitlines() if line.startswith("| double")]
        self.assertEqual([line.split(" | ")[0] for line in lines],
                         ["| double spp 1", "| double spp 4", "| double adaptive t=1"])
        # spp 1: 36 over 24 channels -> RMSE sqrt(1.5); 8 rays over 8 pixels
        self.assertIn("| double spp 1 | 2 | 0.4000 | 1.00 | 1.225 | 6 | 12.50% |", pooled)
        self.assertIn("| double adaptive t=1 | 2 | 1.0000 | 3.00 | 0.707 | 2 | 0.00% |", pooled)

    def test_plot_has_one_curve_per_kind(self):
        svg = tradeoff_report.svg(tradeoff_report.read_rows(self.raw, self.out), 256, 2)
        self.assertIn(">double spp</text>", svg)
        self.assertIn(">double adaptive</text>", svg)
        # spp 4 has RMSE 0, which a log scale cannot show: one point per curve
        # (spp 1, adaptive t=1), so no lines, and a legend circle each
        self.assertEqual(svg.count("<polyline"), 0)
        self.assertEqual(svg.count("<circle"), 4)
        self.assertIn(">double spp 1</text>", svg)
        self.assertIn(">t=1</text>", svg)


if __name__ == "__main__":
    unittest.main()
