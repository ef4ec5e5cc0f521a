#!/usr/bin/env python3
"""Turns the per-run figures of tests/bench/run.sh into the Markdown tables of
docs/PERFORMANCE.md. Standard library only.

    python3 tests/bench/report.py RAW [OUT.md]

RAW (build/bench/raw.txt) holds two kinds of lines:

    # key: value                      what was measured: date, machine, commands, runs
    kind=K scene=S prog=P k=N ...     one program run, space-separated key=value

kind is bench (a bench scene, prog raycast or embree, with threads), coverage
(hit_share of a scene's --normals image) or testcase (a course testcase, k=0
being the untimed warm-up). status is ok, fail or timeout; the other keys are
the run's figures: wall_s, rss_mib, mesh_bytes, and raycast's --stats keys
(parse_s, build_s, render_s, triangles, mrays) or the anchor's (build_ms,
single_mrays, p16_mrays, single_ms, p16_ms, parse_s, triangles).

The machine is shared and noisy, so every figure is a median over runs, and
every ratio of two programs or scenes is the median of the per-run ratios
(run k of one against run k of the other, measured in the same round), never a
ratio of medians.
"""
import statistics
import sys


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def paired(a, b, fa, fb):
    """The median over the run numbers k in both a and b of fa(a[k]) / fb(b[k])."""
    return median([fa(a[k]) / fb(b[k]) for k in sorted(set(a) & set(b))
                   if fa(a[k]) is not None and fb(b[k])])


def field(key, scale=1.0):
    return lambda run: None if num(run.get(key)) is None else num(run[key]) * scale


def fmt(x, kind):
    if x is None:
        return 'n/a'
    formats = {
        'int': lambda: '{:,}'.format(int(round(x))),
        's': lambda: '%.3f' % x if x < 10 else '%.2f' % x,
        'ms': lambda: '%.1f' % x if x < 100 else '%.0f' % x,
        'rate': lambda: '%.2f' % x if x < 10 else '%.1f' % x,
        'ratio': lambda: '%.2f' % x if x < 100 else '%.0f' % x,
        'mib': lambda: '%.0f' % x,
        'share': lambda: '%.1f%%' % (100 * x),
    }
    return formats[kind]()


def nruns(n):
    return '1 run' if n == '1' else '%s runs' % n


class Raw:
    """The parsed raw file: meta (the '# key: value' lines) and runs (dicts)."""

    def __init__(self, lines):
        self.meta, self.runs = {}, []
        for line in lines:
            line = line.rstrip('\n')
            if line.startswith('# ') and ': ' in line:
                key, value = line[2:].split(': ', 1)
                self.meta[key] = value
            elif line and not line.startswith('#'):
                self.runs.append(dict(t.split('=', 1) for t in line.split(' ') if '=' in t))
        self.threads = self.meta.get('threads', '2')

    def scenes(self, kind):
        """The scenes of one kind, in the order they were first measured."""
        out = []
        for r in self.runs:
            if r.get('kind') == kind and r['scene'] not in out:
                out.append(r['scene'])
        return out

    def select(self, kind, scene, prog, threads=None, ok=True):
        """{k: run} of the matching runs (only the successful ones unless ok=False)."""
        return {int(r['k']): r for r in self.runs
                if r.get('kind') == kind and r.get('scene') == scene and r.get('prog') == prog
                and (threads is None or r.get('threads') == threads) and (not ok or r.get('status') == 'ok')}

    def hit_share(self, scene):
        return next((num(r.get('hit_share')) for r in self.runs
                     if r.get('kind') == 'coverage' and r.get('scene') == scene), None)


def col(runs, key):
    return [num(r.get(key)) for r in runs.values()]


def bench_row(raw, scene):
    rc = raw.select('bench', scene, 'raycast', raw.threads)
    em = raw.select('bench', scene, 'embree', raw.threads)
    tri = median(col(rc, 'triangles')) or median(col(em, 'triangles'))
    if not rc:
        failed = raw.select('bench', scene, 'raycast', raw.threads, ok=False)
        what = ', '.join(sorted(set(r['status'] for r in failed.values()))) or 'not run'
        return '| %s | %s | %s |' % (scene, fmt(tri, 'int'), ' | '.join([what] + ['n/a'] * 10))
    mbps = median([num(r['mesh_bytes']) / 1e6 / num(r['parse_s']) for r in rc.values()
                   if num(r.get('mesh_bytes')) and num(r.get('parse_s'))])
    cells = [fmt(tri, 'int'), fmt(raw.hit_share(scene), 'share'),
             fmt(median(col(rc, 'parse_s')), 's'), fmt(mbps, 'mib'),
             fmt(median(col(rc, 'build_s')), 's'), fmt(median(col(rc, 'render_s')), 's'),
             fmt(median(col(rc, 'wall_s')), 's'), fmt(median(col(rc, 'mrays')), 'rate'),
             fmt(median(col(rc, 'rss_mib')), 'mib'),
             fmt(paired(rc, em, field('build_s', 1000.0), field('build_ms')), 'ratio'),
             fmt(paired(rc, em, field('mrays'), field('single_mrays')), 'ratio'),
             fmt(paired(rc, em, field('mrays'), field('p16_mrays')), 'ratio')]
    return '| %s | %s |' % (scene, ' | '.join(cells))


def bench_table(raw, bench):
    m = raw.meta
    if any(r.get('prog') == 'embree' for r in raw.runs):
        intro = ('Bench scenes: %s of `%s`, alternating with %s of `%s` (raycast renders one cold frame per '
                 'process, wall s is its whole process; each Embree run reports its own median of 3 BVH builds '
                 'and of 5 frames after a warm-up frame). Figures are medians over runs; ratios are medians of '
                 'the per-run ratios raycast / Embree (run k against run k): a build ratio above 1 means raycast '
                 'builds slower, a Mrays/s ratio below 1 means it traces slower. Peak RSS: `/usr/bin/time -f %%M` '
                 'of the whole process.' % (nruns(m.get('runs')), m.get('raycast_cmd', '?'),
                                            nruns(m.get('runs')), m.get('embree_cmd', '?')))
    else:
        intro = ('Bench scenes: %s of `%s` (one cold frame per process, wall s is the whole process); '
                 'figures are medians over runs. The Embree anchor was not run: no ratios. Peak RSS: '
                 '`/usr/bin/time -f %%M` of the whole process.' % (nruns(m.get('runs')), m.get('raycast_cmd', '?')))
    return ['', intro, '',
            '| scene | triangles | hit pixels | parse s | OBJ MB/s | build s | render s | wall s | Mrays/s '
            '| peak RSS MiB | build / Embree MEDIUM | Mrays/s / Embree 1-ray | Mrays/s / Embree 16-ray |',
            '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|'] + [bench_row(raw, s) for s in bench]


def embree_table(raw, bench):
    rows = []
    for s in bench:
        em = raw.select('bench', s, 'embree', raw.threads)
        if em:
            rows.append('| %s | %s | %s | %s | %s | %s |' % (
                s, fmt(median(col(em, 'parse_s')), 's'), fmt(median(col(em, 'build_ms')), 'ms'),
                fmt(median(col(em, 'single_mrays')), 'rate'), fmt(median(col(em, 'p16_mrays')), 'rate'),
                fmt(median(col(em, 'rss_mib')), 'mib')))
    if not rows:
        return []
    return ['', 'The Embree anchor in the same runs (%s threads, MEDIUM quality BVH):' % raw.threads, '',
            '| scene | its OBJ parse s | build ms | 1-ray Mrays/s | 16-ray Mrays/s | peak RSS MiB |',
            '|---|---:|---:|---:|---:|---:|'] + rows


def multi_table(raw, bench):
    """Scenes named BASE_multi (several objects around BASE's mesh) against BASE alone, at each thread
    count measured for both (the run's, and one thread, whose figures swing less on a shared machine)."""
    rows = []
    for s in bench:
        base = s[:-len('_multi')] if s.endswith('_multi') else None
        if base not in bench:
            continue
        for threads in dict.fromkeys([raw.threads, '1']):
            a = raw.select('bench', s, 'raycast', threads)
            b = raw.select('bench', base, 'raycast', threads)
            if not (a and b):
                continue
            rows.append('| %s | %s | %s | %s | %s | %s | %s |' % (
                s, base, threads, fmt(raw.hit_share(s), 'share'), fmt(median(col(a, 'mrays')), 'rate'),
                fmt(median(col(b, 'mrays')), 'rate'), fmt(paired(a, b, field('mrays'), field('mrays')), 'ratio')))
    if not rows:
        return []
    return ['', 'Several objects against the lone mesh: Mrays/s of each, and the median of the per-run ratios '
            '(run k of both from the same round):', '',
            '| scene | against | threads | hit pixels | Mrays/s | its Mrays/s | ratio |',
            '|---|---|---:|---:|---:|---:|---:|'] + rows


def pipeline_seconds(run, build='build_ms'):
    """The Embree anchor's time to image: its OBJ parse, its build (the median of its builds, or with
    build='build_first_ms' its first) and one 16-ray frame (no process start, no image write)."""
    parts = [num(run.get('parse_s')), num(run.get(build)), num(run.get('p16_ms'))]
    if None in parts:
        return None
    return parts[0] + parts[1] / 1000 + parts[2] / 1000


def first_build_pipeline_seconds(run):
    return pipeline_seconds(run, 'build_first_ms')


def pipeline_table(raw, bench):
    """Issue 18's figure: raycast's whole process against the anchor's pipeline, run k against run k."""
    rows = []
    for s in bench:
        rc, em = raw.select('bench', s, 'raycast', raw.threads), raw.select('bench', s, 'embree', raw.threads)
        if not (rc and em):
            continue
        rows.append('| %s | %s | %s | %s | %s | %s | %s |' % (
            s, fmt(median(col(rc, 'wall_s')), 's'), fmt(median([pipeline_seconds(r) for r in em.values()]), 's'),
            fmt(paired(rc, em, field('wall_s'), pipeline_seconds), 'ratio'),
            fmt(median([first_build_pipeline_seconds(r) for r in em.values()]), 's'),
            fmt(paired(rc, em, field('wall_s'), first_build_pipeline_seconds), 'ratio'),
            fmt(paired(rc, em, field('mrays'), field('p16_mrays')), 'ratio')))
    if not rows:
        return []
    return ['', 'Time to image: raycast\'s whole process (wall s) against the Embree pipeline (its OBJ parse, its '
            'MEDIUM build and one 16-ray-packet frame, which leave out its process start and image write), '
            'medians; ratio = median of the per-run ratios. The pipeline\'s build is the median of the anchor\'s '
            'builds in one process, whose later builds reuse memory the first touched; "first build" puts its '
            'first build in its place, the one a process that builds once (as raycast does) pays.', '',
            '| scene | raycast whole process s | Embree pipeline s | ratio | Embree pipeline, first build s '
            '| ratio to it | render Mrays/s / Embree 16-ray |',
            '|---|---:|---:|---:|---:|---:|---:|'] + rows


def scaling_table(raw, bench):
    rows = []
    for s in bench:
        t1 = raw.select('bench', s, 'raycast', '1')
        if not t1:
            continue
        tn = raw.select('bench', s, 'raycast', raw.threads)
        e1, en = raw.select('bench', s, 'embree', '1'), raw.select('bench', s, 'embree', raw.threads)
        rows.append('| %s | %s | %s | %s | %s | %s |' % (
            s, fmt(median(col(t1, 'render_s')), 's'), fmt(median(col(tn, 'render_s')), 's'),
            fmt(paired(t1, tn, field('render_s'), field('render_s')), 'ratio'),
            fmt(paired(e1, en, field('single_ms'), field('single_ms')), 'ratio'),
            fmt(paired(e1, en, field('p16_ms'), field('p16_ms')), 'ratio')))
    if not rows:
        return []
    return ['', 'Thread scaling: render s with `--threads 1` and `--threads %s` (run k of each alternating); '
            'speedup = median of per-run ratios; the Embree anchor\'s frame times likewise.' % raw.threads, '',
            '| scene | 1 thread | %s threads | speedup | Embree 1-ray speedup | Embree 16-ray speedup |' % raw.threads,
            '|---|---:|---:|---:|---:|---:|'] + rows


def growth(raw, small='bunny', large='synth4m'):
    a, b = raw.select('bench', small, 'raycast', raw.threads), raw.select('bench', large, 'raycast', raw.threads)
    ra, rb = median(col(a, 'render_s')), median(col(b, 'render_s'))
    if not (ra and rb):
        return []
    ta, tb = median(col(a, 'triangles')), median(col(b, 'triangles'))
    lines = ['', 'Render time growth, %s (%s triangles) to %s (%s): %s s to %s s (medians), x%s render time for '
             'x%s triangles (median of the per-round ratios).' % (
                 small, fmt(ta, 'int'), large, fmt(tb, 'int'), fmt(ra, 's'), fmt(rb, 's'),
                 fmt(paired(b, a, field('render_s'), field('render_s')), 'ratio'),
                 fmt(tb / ta, 'ratio') if ta and tb else 'n/a')]
    ea, eb = raw.select('bench', small, 'embree', raw.threads), raw.select('bench', large, 'embree', raw.threads)
    for mode, key in (('1-ray', 'single_ms'), ('16-ray', 'p16_ms')):
        x = paired(eb, ea, field(key), field(key))
        if x:
            lines.append('Embree %s in the same rounds: x%s frame time.' % (mode, fmt(x, 'ratio')))
    ha, hb = raw.hit_share(small), raw.hit_share(large)
    if ha and hb:
        lines.append('The %s frame hits on %s of its pixels, the %s frame on %s (x%s); per hit pixel, render '
                     'time grows x%s.' % (large, fmt(hb, 'share'), small, fmt(ha, 'share'), fmt(hb / ha, 'ratio'),
                                          fmt(rb / hb / (ra / ha), 'ratio')))
    return lines


def testcase_table(raw):
    tcs = raw.scenes('testcase')
    if not tcs:
        return []
    m = raw.meta
    lines = ['', 'Course testcases: whole-process wall time of `%s`, median of %s (started directly from bash; '
             'one extra warm-up run under `/usr/bin/time` gives the peak RSS). Starting a process at all '
             '(`/bin/true`, measured the same way) costs %s ms here.' % (
                 m.get('testcase_cmd', '?'), nruns(m.get('testcase_runs')), m.get('process_start_ms', '?')),
             '', '| testcase | wall ms | x process start | peak RSS MiB |', '|---|---:|---:|---:|']
    start = num(m.get('process_start_ms'))
    for s in tcs:
        rs = raw.select('testcase', s, 'raycast')
        walls = [num(r.get('wall_s')) * 1000 for k, r in rs.items() if k > 0]
        rss = [num(r.get('rss_mib')) for k, r in rs.items() if k == 0]
        failed = ', '.join(sorted(set(r['status'] for r in raw.select('testcase', s, 'raycast', ok=False).values())))
        wall = median(walls) if walls else None
        lines.append('| %s | %s | %s | %s |' % (s, fmt(wall, 'ms') if walls else failed or 'n/a',
                                               fmt(wall / start if wall and start else None, 'ratio'),
                                               fmt(median(rss), 'mib')))
    return lines


def failure_notes(raw):
    notes = []
    for r in raw.runs:
        if r.get('status', 'ok') == 'ok':
            continue
        what = ('timed out after %s s' % raw.meta.get('timeout', '?') if r['status'] == 'timeout'
                else 'failed with exit status %s' % r.get('rc'))
        notes.append('%s: %s%s run %s %s (log %s.err)' % (
            r.get('scene'), r.get('prog'), ' --threads %s' % r['threads'] if r.get('threads') else '',
            r.get('k'), what, r.get('log')))
    return ['', 'Notes:', ''] + ['- ' + n for n in notes] if notes else []


def report(raw):
    m = raw.meta
    lines = ['Measured %s on %s; %s.' % (m.get('date', '?'), m.get('machine', '?'), m.get('compiler', '?'))]
    if m.get('load_start'):
        lines.append('Load average (1, 5, 15 min) at the start: %s; at the end: %s.' % (
            m['load_start'], m.get('load_end', '?')))
    version = next((r['embree_version'] for r in raw.runs if r.get('embree_version')), None)
    lines.append('raycast %s; Embree anchor%s: %s.' % (m.get('raycast', '?'), ' (Embree %s)' % version if version else '',
                                                      m.get('embree', 'not run')))
    bench = raw.scenes('bench')
    if bench:
        for section in (bench_table, embree_table, pipeline_table, multi_table, scaling_table):
            lines += section(raw, bench)
        lines += growth(raw)
    lines += testcase_table(raw) + failure_notes(raw)
    return '\n'.join(lines) + '\n'


def main(argv):
    if len(argv) not in (2, 3):
        sys.stderr.write('usage: report.py RAW [OUT.md]\n')
        return 2
    with open(argv[1], encoding='utf-8') as f:
        text = report(Raw(f))
    if len(argv) == 3:
        with open(argv[2], 'w', encoding='utf-8') as f:
            f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
