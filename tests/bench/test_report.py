#!/usr/bin/env python3
"""tests/bench/report.py on a hand-made raw file whose medians and ratios can be
checked by hand (CTest: bench.report). Standard library only."""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import report  # noqa: E402
import runs  # noqa: E402

# Three rounds: raycast's Mrays/s 10, 40, 20 on bunny (median 20, mean 23.3),
# Embree's 1-ray 10, 10, 40 (per-run ratios 1, 4, 0.5: median 1.00, while the
# ratio of the medians would be 2.00), bunny_multi 9, 32, 19 (against bunny
# 0.9, 0.8, 0.95: median 0.90, ratio of medians 0.95). A failed fourth run of
# bunny_multi must count nowhere but in the notes. The anchor's pipeline (parse
# + build + one 16-ray frame) is 0.05, 0.03, 0.08 s against raycast's whole
# process 0.3, 0.1, 0.2 s: per-run ratios 6, 3.33, 2.5, median 3.33 (ratio of
# the medians: 4.00); with the anchor's first builds 30, 30, 60 ms in place of
# its medians, 0.06, 0.05, 0.10 s: ratios 5, 2, 2, median 2.00. A testcase's wall times 8, 12, 10 ms (the warm-up run
# k=0 left out: median 10.0) against a process start of 4 ms: x2.50. With one
# thread, bunny 5, 8, 6 and bunny_multi 4.75, 7.6, 5.7 Mrays/s: 0.95 each run.
RAW = """\
# date: today
# machine: test CPU
# threads: 2
# runs: 3
# raycast_cmd: raycast --threads 2 SCENE OUT.bmp
# process_start_ms: 4.0
kind=bench scene=bunny prog=raycast threads=2 k=1 status=ok triangles=100 render_s=0.2 wall_s=0.3 mrays=10 build_s=0.010
kind=bench scene=bunny prog=embree threads=2 k=1 status=ok triangles=100 single_mrays=10 build_ms=20 build_first_ms=30 parse_s=0.01 p16_ms=20
kind=bench scene=bunny_multi prog=raycast threads=2 k=1 status=ok triangles=100 render_s=0.3 mrays=9
kind=bench scene=bunny prog=raycast threads=2 k=2 status=ok triangles=100 render_s=0.05 wall_s=0.1 mrays=40 build_s=0.030
kind=bench scene=bunny prog=embree threads=2 k=2 status=ok triangles=100 single_mrays=10 build_ms=10 build_first_ms=30 parse_s=0.01 p16_ms=10
kind=bench scene=bunny_multi prog=raycast threads=2 k=2 status=ok triangles=100 render_s=0.1 mrays=32
kind=bench scene=bunny prog=raycast threads=2 k=3 status=ok triangles=100 render_s=0.1 wall_s=0.2 mrays=20 build_s=0.020
kind=bench scene=bunny prog=embree threads=2 k=3 status=ok triangles=100 single_mrays=40 build_ms=40 build_first_ms=60 parse_s=0.01 p16_ms=30
kind=bench scene=bunny_multi prog=raycast threads=2 k=3 status=ok triangles=100 render_s=0.2 mrays=19
kind=bench scene=bunny_multi prog=raycast threads=2 k=4 status=fail rc=1 mrays=1000 log=logs/x
kind=bench scene=bunny prog=raycast threads=1 k=1 status=ok triangles=100 render_s=0.4 mrays=5
kind=bench scene=bunny_multi prog=raycast threads=1 k=1 status=ok triangles=100 render_s=0.4 mrays=4.75
kind=bench scene=bunny prog=raycast threads=1 k=2 status=ok triangles=100 render_s=0.1 mrays=8
kind=bench scene=bunny_multi prog=raycast threads=1 k=2 status=ok triangles=100 render_s=0.1 mrays=7.6
kind=bench scene=bunny prog=raycast threads=1 k=3 status=ok triangles=100 render_s=0.2 mrays=6
kind=bench scene=bunny_multi prog=raycast threads=1 k=3 status=ok triangles=100 render_s=0.2 mrays=5.7
kind=coverage scene=bunny hit_share=0.232
kind=testcase scene=scene01 prog=raycast k=0 status=ok wall_s=0.050 rss_mib=3
kind=testcase scene=scene01 prog=raycast k=1 status=ok wall_s=0.008
kind=testcase scene=scene01 prog=raycast k=2 status=ok wall_s=0.012
kind=testcase scene=scene01 prog=raycast k=3 status=ok wall_s=0.010
kind=coverage scene=bunny_multi hit_share=0.355
"""


def cells(text, first):
    """The cells of the table row whose first cell is `first`, in the table headed by a line starting
    with '| scene | triangles' (main) or '| scene | against' (several objects)."""
    rows = [line for line in text.splitlines() if line.startswith('| %s |' % first)]
    return [[c.strip() for c in row.strip('|').split('|')] for row in rows]


class ReportTest(unittest.TestCase):
    def setUp(self):
        self.text = report.report(report.Raw(RAW.splitlines(True)))

    def test_medians_over_runs(self):
        main = cells(self.text, 'bunny')[0]   # the main table's row comes first
        self.assertEqual(main[0:3], ['bunny', '100', '23.2%'])
        self.assertEqual(main[6], '0.100')   # render s: median of 0.2, 0.05, 0.1
        self.assertEqual(main[7], '0.200')   # wall s
        self.assertEqual(main[8], '20.0')    # Mrays/s: median of 10, 40, 20, not the mean 23.3

    def test_ratios_are_medians_of_per_run_ratios(self):
        main = cells(self.text, 'bunny')[0]
        self.assertEqual(main[10], '0.50')    # build: 10/20, 30/10, 20/40 (ratio of medians: 1.00)
        self.assertEqual(main[11], '1.00')   # Mrays/s / Embree 1-ray: 1, 4, 0.5
        self.assertEqual(main[12], 'n/a')    # no 16-ray figures

    def test_several_objects_against_the_lone_mesh(self):
        rows = [r for r in cells(self.text, 'bunny_multi') if len(r) == 7]
        main = cells(self.text, 'bunny_multi')[0]
        self.assertEqual(main[8], '19.0')   # the failed run's 1000 Mrays/s is left out
        self.assertEqual(rows, [['bunny_multi', 'bunny', '2', '35.5%', '19.0', '20.0', '0.90'],
                                ['bunny_multi', 'bunny', '1', '35.5%', '5.70', '6.00', '0.95']])

    def test_time_to_image_against_the_anchors_pipeline(self):
        rows = cells(self.text, 'bunny')
        pipeline = [r for r in rows if len(r) == 7]
        self.assertEqual(pipeline, [['bunny', '0.200', '0.050', '3.33', '0.060', '2.00', 'n/a']])

    def test_testcases_against_process_start(self):
        self.assertEqual(cells(self.text, 'scene01'), [['scene01', '10.0', '2.50', '3']])

    def test_failed_run_noted(self):
        self.assertIn('- bunny_multi: raycast --threads 2 run 4 failed with exit status 1 (log logs/x.err)',
                      self.text)

    def test_main_writes_the_file_it_prints(self):
        with tempfile.TemporaryDirectory() as d:
            raw, md = os.path.join(d, 'raw.txt'), os.path.join(d, 'results.md')
            with open(raw, 'w', encoding='utf-8') as f:
                f.write(RAW)
            with open(os.devnull, 'w') as null:
                stdout, sys.stdout = sys.stdout, null
                try:
                    self.assertEqual(report.main(['report.py', raw, md]), 0)
                finally:
                    sys.stdout = stdout
            with open(md, encoding='utf-8') as f:
                self.assertEqual(f.read(), self.text)


class AnchorOutputTest(unittest.TestCase):
    def test_the_first_build_is_read_beside_the_median(self):
        out = ('embree 3.13.5\n'
               '[medium] build: median 581.0 ms  min 576.5 ms  (3 builds, all: 878.3 581.0 576.5 )  embree_mem=258.0 MiB\n'
               'RESULT kind=build quality=medium build_ms_median=581.00 build_ms_min=576.50 embree_mem_mib=258.00\n')
        f = runs.parse_embree(out)
        self.assertEqual((f['build_ms'], f['build_first_ms']), ('581.00', '878.3'))


if __name__ == '__main__':
    unittest.main()
