#!/usr/bin/env bash
# tests/bench/run.sh - measures raycast on the bench scenes and the course
# testcases, side by side with the Embree anchor, and prints a Markdown table
# for docs/PERFORMANCE.md. A measuring script, not a test: it
# prints figures and only fails when it cannot measure.
#
# The machine is shared and noisy, so the two programs alternate (raycast run k,
# Embree run k, raycast run k+1, ...), every figure is a median over runs, and
# every ratio is the median of per-run ratios (run k of raycast against run k
# of Embree), never a ratio of medians (except the growth figure, which
# compares two different scenes).
#
# Needs only bash, coreutils, python3 (standard library), cmake, g++ and
# /usr/bin/time; Embree 3 (libembree-dev) for the anchor.
set -euo pipefail
export LC_ALL=C   # '.' as the decimal point in $EPOCHREALTIME and in every tool

usage() {
    cat <<'EOF'
usage: tests/bench/run.sh [options]

Builds raycast (Release) and the Embree anchor, then measures:
  * each bench scene (1920x1080): RUNS runs of
      raycast --threads 2 --stats --quiet SCENE OUT.bmp
    alternating with RUNS runs of
      embree_bench SCENE --quality medium --modes single,p16 --threads 2
    (plus RUNS runs of raycast --threads 1 and of the anchor with --threads 1 on
    bunny and synth4m, for thread scaling; one untimed --normals run per
    scene, for the share of pixels that hit; and RUNS back-to-back pairs of
    bunny and synth4m, for the growth of render time);
  * the 7 course testcases (testcases/scene0[1-7]*.txt): whole-process wall time.
Prints a Markdown table, also written to build/bench/results.md; the per-run
figures go to build/bench/raw.txt, every program's output to build/bench/logs/.

options:
  --quick              smoke run: RUNS=1, 3 testcase runs, synth4m left out
                       (unless named in --scenes)
  --scenes "A B ..."   what to measure (default: bunny dragon igea synth1m synth4m course)
                       bench scenes: bunny dragon igea synth1m synth4m and their
                       *_512 variants (e.g. bunny_512); 'course' = the 7 testcases,
                       or single ones by prefix (scene01 ... scene07)
  --with-512           add the 512x512 variant of every selected bench scene
  --runs N             runs per bench scene and program (default 5, env RUNS)
  --testcase-runs N    runs per course testcase (default 11, env TESTCASE_RUNS)
  --timeout S          limit per program run in seconds (default 600, env RUN_TIMEOUT)
  --no-build           use build/raycast as it is (no cmake)
  --no-embree          do not build or run the Embree anchor (ratios are n/a)
  --prepare-only       build, generate meshes and scene copies, then stop
  --report-only        recompute results.md from the existing build/bench/raw.txt
  -h, --help           this help

environment:
  SHARED_DIR     the shared folder (default: PROJECT/../shared); only read, never written
  RUNS, TESTCASE_RUNS, RUN_TIMEOUT   as the options above
  RAYCAST        the binary to measure (default: build/raycast, built first; when set: no build)
  SCALING_SCENES bench scenes also run with --threads 1 (default "bunny synth4m")
  CXX            compiler for the Embree anchor (default g++)

Exit status: 0 when every run succeeded, 1 when some run failed or timed out
(the table is printed all the same, with notes), 2 on bad usage or when
nothing can be measured.
EOF
}

die() { echo "run.sh: error: $*" >&2; exit 2; }
note() { echo "== $*" >&2; }
warn() { echo "run.sh: warning: $*" >&2; }

# ------------------------------------------------------------------ options
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$here/../.." && pwd)
BUILD=$ROOT/build
OUT=$BUILD/bench
RAW=$OUT/raw.txt
RESULTS=$OUT/results.md
THREADS=2

RUNS=${RUNS:-5}
TESTCASE_RUNS=${TESTCASE_RUNS:-11}
RUN_TIMEOUT=${RUN_TIMEOUT:-600}
SCALING_SCENES=${SCALING_SCENES:-bunny synth4m}
quick=0 scenes_arg="" with512=0 do_build=1 use_embree=1 prepare_only=0 report_only=0
runs_given=0 tc_runs_given=0

while (($#)); do
    case $1 in
        --quick) quick=1 ;;
        --scenes) (($# >= 2)) || die "--scenes needs a list"; scenes_arg=$2; shift ;;
        --scenes=*) scenes_arg=${1#*=} ;;
        --with-512) with512=1 ;;
        --runs) (($# >= 2)) || die "--runs needs a number"; RUNS=$2; runs_given=1; shift ;;
        --testcase-runs) (($# >= 2)) || die "--testcase-runs needs a number"; TESTCASE_RUNS=$2; tc_runs_given=1; shift ;;
        --timeout) (($# >= 2)) || die "--timeout needs seconds"; RUN_TIMEOUT=$2; shift ;;
        --no-build) do_build=0 ;;
        --no-embree) use_embree=0 ;;
        --prepare-only) prepare_only=1 ;;
        --report-only) report_only=1 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "run.sh: error: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    esac
    shift
done
if ((quick)); then
    ((runs_given)) || RUNS=1
    ((tc_runs_given)) || TESTCASE_RUNS=3
fi
[[ $RUNS =~ ^[1-9][0-9]*$ ]] || die "RUNS must be a positive integer, not '$RUNS'"
[[ $TESTCASE_RUNS =~ ^[1-9][0-9]*$ ]] || die "TESTCASE_RUNS must be a positive integer, not '$TESTCASE_RUNS'"
[[ $RUN_TIMEOUT =~ ^[1-9][0-9]*$ ]] || die "the timeout must be a whole number of seconds, not '$RUN_TIMEOUT'"

command -v python3 >/dev/null || die "python3 is needed (standard library only)"

# ------------------------------------------------------------------ python helper
# Parsing, medians and the table: python3, standard library only.
IFS= read -r -d '' HELPER <<'PYEOF' || true
import os, re, statistics, subprocess, sys

OBJ_RE = re.compile(r'(\bobj_file\s+)(\S+)')
SYNTH_RE = re.compile(r'^synth_(\d+)([kKmM]?)\.obj$')
STAT_RE = re.compile(r'^\s*([A-Za-z_][\w.]*)\s*:\s*(\S+)(?:\s+\S+)?\s*$')
NUM_RE = re.compile(r'^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$')


def die(msg):
    sys.stderr.write('run.sh: error: %s\n' % msg)
    sys.exit(2)


def resolve_mesh(scene, ref):
    """obj_file as raycast and the anchor read it: the scene's folder first, then the cwd."""
    if os.path.isabs(ref):
        return ref if os.path.isfile(ref) else None
    for base in (os.path.dirname(os.path.abspath(scene)), os.getcwd()):
        cand = os.path.normpath(os.path.join(base, ref))
        if os.path.isfile(cand):
            return cand
    return None


def mesh_bytes(scene):
    total = 0
    try:
        text = open(scene, encoding='utf-8', errors='replace').read()
    except OSError:
        return None
    for m in OBJ_RE.finditer(text):
        p = resolve_mesh(scene, m.group(2))
        if p is None:
            return None
        total += os.path.getsize(p)
    return total


def prepare_scene(src, dst, cache):
    """Copy a bench scene, its obj_file lines made absolute; print 'N PATH' for each
    synthetic mesh that must be generated first."""
    text = open(src, encoding='utf-8').read()
    todo = []

    def repl(m):
        ref = m.group(2)
        p = resolve_mesh(src, ref)
        if p is None:
            s = SYNTH_RE.match(os.path.basename(ref))
            if not s:
                die('%s: mesh %s not found' % (src, ref))
            n = int(s.group(1)) * {'': 1, 'k': 1000, 'm': 1000000}[s.group(2).lower()]
            p = os.path.join(cache, os.path.basename(ref))
            if not os.path.isfile(p) and (n, p) not in todo:
                todo.append((n, p))
        if re.search(r'\s', p):
            die('mesh path with whitespace cannot go in a scene file: %s' % p)
        return m.group(1) + p

    out = OBJ_RE.sub(repl, text)
    tmp = dst + '.tmp'
    with open(tmp, 'w', encoding='utf-8', newline='\n') as f:
        f.write(out)
    os.replace(tmp, dst)
    for n, p in todo:
        print(n, p)


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return None


def read(path):
    try:
        return open(path, encoding='utf-8', errors='replace').read()
    except OSError:
        return ''


def parse_raycast(err):
    stats = {}
    for line in err.splitlines():
        m = STAT_RE.match(line)
        if m and m.group(1) not in ('raycast', 'usage', 'error', 'warning'):
            stats[m.group(1)] = m.group(2)
    # Mrays/s as rays / render_s at full precision (raycast prints mrays_per_s rounded,
    # which is 0.000 on a tiny image); raycast's own figure is kept beside it
    if num(stats.get('rays')) and num(stats.get('render_s')):
        stats['mrays'] = '%.6g' % (num(stats['rays']) / num(stats['render_s']) / 1e6)
    elif num(stats.get('mrays_per_s')) is not None:
        stats['mrays'] = stats['mrays_per_s']
    return stats


def parse_embree(out):
    f = {}
    for line in out.splitlines():
        if line.startswith('embree ') and 'embree_version' not in f:
            f['embree_version'] = line.split()[1]
        if not line.startswith('RESULT '):
            continue
        kv = dict(t.split('=', 1) for t in line.split()[1:] if '=' in t)
        kind = kv.get('kind')
        if kind == 'scene':
            f['triangles'] = kv.get('triangles')
            f['parse_s'] = '%.4f' % (num(kv.get('parse_ms')) / 1000) if num(kv.get('parse_ms')) is not None else None
        elif kind == 'build' and kv.get('quality') == 'medium':
            f['build_ms'] = kv.get('build_ms_median')
        elif kind == 'trace' and kv.get('quality') == 'medium':
            f[kv.get('mode', '?') + '_ms'] = kv.get('ms_median')
            f[kv.get('mode', '?') + '_mrays'] = kv.get('mrays_median')
            f['hit_fraction'] = kv.get('hit_fraction')
        elif kind == 'memory':
            f['self_peak_rss_mib'] = kv.get('peak_rss_mib')
    return {k: v for k, v in f.items() if v is not None}


def record(args):
    """record RAW LOG T0 T1 SCENEFILE key=value...: one raw line per program run."""
    raw, log, t0, t1, scene = args[:5]
    fields = dict(a.split('=', 1) for a in args[5:])
    rc = int(fields.get('rc', '0'))
    fields['status'] = 'ok' if rc == 0 else 'timeout' if rc in (124, 137) else 'fail'
    fields['wall_s'] = '%.4f' % (float(t1) - float(t0))
    rss = [l.strip() for l in read(log + '.time').splitlines() if l.strip().isdigit()]
    if rss:
        fields['rss_mib'] = '%.1f' % (int(rss[-1]) / 1024)
    mb = mesh_bytes(scene)
    if mb:
        fields['mesh_bytes'] = str(mb)
    if fields.get('prog') == 'embree':
        parsed = parse_embree(read(log + '.out'))
    else:
        parsed = parse_raycast(read(log + '.err'))
    for k, v in parsed.items():
        v = re.sub(r'\s', '_', v)
        if k in fields and fields[k] != v:
            k = fields['prog'] + '_' + k   # e.g. the thread count raycast reports it used
        fields.setdefault(k, v)
    fields['log'] = log
    with open(raw, 'a', encoding='utf-8') as f:
        f.write(' '.join('%s=%s' % kv for kv in fields.items()) + '\n')
    # one progress line
    g = fields.get
    if fields['status'] != 'ok':
        msg = '%s (exit %d), see %s.err' % (fields['status'].upper(), rc, log)
    elif g('prog') == 'embree':
        msg = 'build %s ms, 1-ray %s, 16-ray %s Mrays/s' % (g('build_ms', '?'), g('single_mrays', '?'), g('p16_mrays', '?'))
    elif 'render_s' in fields:
        msg = 'parse %s s, build %s s, render %s s, %s Mrays/s' % (
            g('parse_s', '?'), g('build_s', '?'), g('render_s'), g('mrays', '?'))
    else:
        msg = 'no --stats figures'
    print('%s, wall %.2f s%s' % (msg, float(fields['wall_s']),
                                 ', peak RSS %s MiB' % g('rss_mib') if 'rss_mib' in fields else ''))


# ---------------------------------------------------------------- report
def fmt(x, kind):
    if x is None:
        return 'n/a'
    if kind == 'int':
        return '{:,}'.format(int(round(x)))
    if kind == 's':
        return '%.3f' % x if x < 10 else '%.2f' % x
    if kind == 'ms':
        return '%.1f' % x if x < 100 else '%.0f' % x
    if kind == 'rate':
        return '%.2f' % x if x < 10 else '%.1f' % x
    if kind == 'ratio':
        return '%.2f' % x if x < 100 else '%.0f' % x
    if kind == 'mib':
        return '%.0f' % x
    if kind == 'share':
        return '%.1f%%' % (100 * x)
    return str(x)


def nruns(n):
    return '1 run' if n == '1' else '%s runs' % n


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def report(raw_path, md_path):
    meta, runs = {}, []
    for line in open(raw_path, encoding='utf-8'):
        line = line.rstrip('\n')
        if line.startswith('# ') and ': ' in line:
            k, v = line[2:].split(': ', 1)
            meta[k] = v
        elif line and not line.startswith('#'):
            runs.append(dict(t.split('=', 1) for t in line.split(' ') if '=' in t))
    threads = meta.get('threads', '2')
    order = []
    for r in runs:
        if r.get('kind') in ('bench', 'testcase') and (r['kind'], r['scene']) not in order:
            order.append((r['kind'], r['scene']))

    def sel(kind, scene, prog, thr=None, ok=True):
        out = {}
        for r in runs:
            if r.get('kind') == kind and r.get('scene') == scene and r.get('prog') == prog \
                    and (thr is None or r.get('threads') == thr) and (not ok or r.get('status') == 'ok'):
                out[int(r['k'])] = r
        return out

    def col(rs, key, f=num):
        return [f(r.get(key)) for r in rs.values()]

    def paired(a, b, fa, fb):
        """median over k of fa(a[k]) / fb(b[k])"""
        xs = []
        for k in sorted(set(a) & set(b)):
            x, y = fa(a[k]), fb(b[k])
            if x is not None and y:
                xs.append(x / y)
        return med(xs)

    def g(key, scale=1.0):
        return lambda r: None if num(r.get(key)) is None else num(r.get(key)) * scale

    notes = []
    for r in runs:
        if r.get('status') != 'ok':
            what = 'timed out after %s s' % meta.get('timeout', '?') if r['status'] == 'timeout' else \
                'failed with exit status %s' % r.get('rc')
            last = [l.strip() for l in read(r.get('log', '') + '.err').splitlines() if l.strip()]
            notes.append('%s: %s%s run %s %s%s (log %s.err)' % (
                r.get('scene'), r.get('prog'), ' --threads %s' % r['threads'] if r.get('threads') else '',
                r.get('k'), what, ': "%s"' % last[-1][:160] if last and r['status'] == 'fail' else '', r.get('log')))

    L = []
    L.append('Measured %s on %s; %s.' % (meta.get('date', '?'), meta.get('machine', '?'), meta.get('compiler', '?')))
    if meta.get('load_start'):
        L.append('Load average (1, 5, 15 min) at the start: %s; at the end: %s.' % (
            meta['load_start'], meta.get('load_end', '?')))
    ev = next((r['embree_version'] for r in runs if r.get('embree_version')), None)
    L.append('raycast %s; Embree anchor%s: %s.' % (meta.get('raycast', '?'), ' (Embree %s)' % ev if ev else '',
                                                  meta.get('embree', 'not run')))
    bench = [s for k, s in order if k == 'bench']
    if bench:
        with_embree = any(r.get('prog') == 'embree' for r in runs)
        L.append('')
        if with_embree:
            L.append('Bench scenes: %s of `%s`, alternating with %s of `%s` (raycast renders one cold frame per '
                     'process, wall s is its whole process; each Embree run reports its own median of 3 BVH builds '
                     'and of 5 frames after a warm-up frame). Figures are medians over runs; ratios are medians of '
                     'the per-run ratios raycast / Embree (run k against run k): a build ratio above 1 means raycast '
                     'builds slower, a Mrays/s ratio below 1 means it traces slower. Peak RSS: `/usr/bin/time -f %%M` '
                     'of the whole process.' % (nruns(meta.get('runs')), meta.get('raycast_cmd', '?'),
                                                nruns(meta.get('runs')), meta.get('embree_cmd', '?')))
        else:
            L.append('Bench scenes: %s of `%s` (one cold frame per process, wall s is the whole process); '
                     'figures are medians over runs. The Embree anchor was not run: no ratios. Peak RSS: '
                     '`/usr/bin/time -f %%M` of the whole process.' % (nruns(meta.get('runs')),
                                                                       meta.get('raycast_cmd', '?')))
        L.append('')
        L.append('| scene | triangles | hit pixels | parse s | OBJ MB/s | build s | render s | wall s | Mrays/s '
                 '| peak RSS MiB | build / Embree MEDIUM | Mrays/s / Embree 1-ray | Mrays/s / Embree 16-ray |')
        L.append('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
        share = {r['scene']: num(r.get('hit_share')) for r in runs if r.get('kind') == 'coverage'}
        E = []
        for s in bench:
            rc = sel('bench', s, 'raycast', threads)
            em = sel('bench', s, 'embree', threads)
            tri = med(col(rc, 'triangles')) or med(col(em, 'triangles'))
            mbps = med([num(r.get('mesh_bytes')) / 1e6 / num(r.get('parse_s'))
                        for r in rc.values() if num(r.get('mesh_bytes')) and num(r.get('parse_s'))])
            if not rc:
                allr = sel('bench', s, 'raycast', threads, ok=False)
                what = ', '.join(sorted(set(r['status'] for r in allr.values()))) or 'not run'
                cells = [fmt(tri, 'int'), what] + ['n/a'] * 10
            else:
                cells = [fmt(tri, 'int'), fmt(share.get(s), 'share'), fmt(med(col(rc, 'parse_s')), 's'),
                         fmt(mbps, 'mib'),
                         fmt(med(col(rc, 'build_s')), 's'), fmt(med(col(rc, 'render_s')), 's'),
                         fmt(med(col(rc, 'wall_s')), 's'),
                         fmt(med(col(rc, 'mrays')), 'rate'), fmt(med(col(rc, 'rss_mib')), 'mib'),
                         fmt(paired(rc, em, g('build_s', 1000.0), g('build_ms')), 'ratio'),
                         fmt(paired(rc, em, g('mrays'), g('single_mrays')), 'ratio'),
                         fmt(paired(rc, em, g('mrays'), g('p16_mrays')), 'ratio')]
            L.append('| %s | %s |' % (s, ' | '.join(cells)))
            if em:
                E.append('| %s | %s | %s | %s | %s | %s |' % (
                    s, fmt(med(col(em, 'parse_s')), 's'), fmt(med(col(em, 'build_ms')), 'ms'),
                    fmt(med(col(em, 'single_mrays')), 'rate'), fmt(med(col(em, 'p16_mrays')), 'rate'),
                    fmt(med(col(em, 'rss_mib')), 'mib')))
        if E:
            L.append('')
            L.append('The Embree anchor in the same runs (%s threads, MEDIUM quality BVH):' % threads)
            L.append('')
            L.append('| scene | its OBJ parse s | build ms | 1-ray Mrays/s | 16-ray Mrays/s | peak RSS MiB |')
            L.append('|---|---:|---:|---:|---:|---:|')
            L += E
        S = []
        for s in bench:
            t1 = sel('bench', s, 'raycast', '1')
            if not t1:
                continue
            tn = sel('bench', s, 'raycast', threads)
            e1, en = sel('bench', s, 'embree', '1'), sel('bench', s, 'embree', threads)
            S.append('| %s | %s | %s | %s | %s | %s |' % (
                s, fmt(med(col(t1, 'render_s')), 's'), fmt(med(col(tn, 'render_s')), 's'),
                fmt(paired(t1, tn, g('render_s'), g('render_s')), 'ratio'),
                fmt(paired(e1, en, g('single_ms'), g('single_ms')), 'ratio'),
                fmt(paired(e1, en, g('p16_ms'), g('p16_ms')), 'ratio')))
        if S:
            L.append('')
            L.append('Thread scaling: render s with `--threads 1` and `--threads %s` (run k of each alternating); '
                     'speedup = median of per-run ratios; the Embree anchor\'s frame times likewise.' % threads)
            L.append('')
            L.append('| scene | 1 thread | %s threads | speedup | Embree 1-ray speedup | Embree 16-ray speedup |' % threads)
            L.append('|---|---:|---:|---:|---:|---:|')
            L += S
        a, b = sel('bench', 'bunny', 'raycast', threads), sel('bench', 'synth4m', 'raycast', threads)
        ra, rb = med(col(a, 'render_s')), med(col(b, 'render_s'))
        ta, tb = med(col(a, 'triangles')), med(col(b, 'triangles'))
        if ra and rb:
            L.append('')
            L.append('Render time growth, bunny (%s triangles) to synth4m (%s): %s s to %s s, x%s render time '
                     'for x%s triangles (ratio of the medians above).' % (
                         fmt(ta, 'int'), fmt(tb, 'int'), fmt(ra, 's'), fmt(rb, 's'), fmt(rb / ra, 'ratio'),
                         fmt(tb / ta, 'ratio') if ta and tb else 'n/a'))
            pa, pb = sel('growth', 'bunny', 'raycast', threads), sel('growth', 'synth4m', 'raycast', threads)
            if pa and pb:
                L.append('The same from %s back-to-back pairs (bunny run k, then synth4m run k, nothing in between): '
                         '%s s to %s s (medians), x%s (median of the per-pair ratios).' % (
                             len(set(pa) & set(pb)), fmt(med(col(pa, 'render_s')), 's'),
                             fmt(med(col(pb, 'render_s')), 's'), fmt(paired(pb, pa, g('render_s'), g('render_s')), 'ratio')))
            ea, eb = sel('bench', 'bunny', 'embree', threads), sel('bench', 'synth4m', 'embree', threads)
            for mode, key in (('1-ray', 'single_mrays'), ('16-ray', 'p16_mrays')):
                fa, fb = med(col(ea, key)), med(col(eb, key))
                if fa and fb:
                    L.append('Embree %s in the same runs: x%s frame time (%s to %s Mrays/s).' % (
                        mode, fmt(fa / fb, 'ratio'), fmt(fa, 'rate'), fmt(fb, 'rate')))
            ha, hb = share.get('bunny'), share.get('synth4m')
            if ha and hb:
                L.append('The synth4m frame hits on %s of its pixels, the bunny frame on %s (x%s); per hit pixel, '
                         'render time grows x%s.' % (fmt(hb, 'share'), fmt(ha, 'share'), fmt(hb / ha, 'ratio'),
                                                     fmt(rb / hb / (ra / ha), 'ratio')))
    tcs = [s for k, s in order if k == 'testcase']
    if tcs:
        L.append('')
        L.append('Course testcases: whole-process wall time of `%s`, median of %s (started directly from bash; '
                 'one extra warm-up run under `/usr/bin/time` gives the peak RSS). Starting a process at all '
                 '(`/bin/true`, measured the same way) costs %s ms here.' % (
                     meta.get('testcase_cmd', '?'), nruns(meta.get('testcase_runs')), meta.get('process_start_ms', '?')))
        L.append('')
        L.append('| testcase | wall ms | peak RSS MiB |')
        L.append('|---|---:|---:|')
        for s in tcs:
            rs = sel('testcase', s, 'raycast')
            walls = [num(r.get('wall_s')) * 1000 for k, r in rs.items() if k > 0]
            rss = [num(r.get('rss_mib')) for k, r in rs.items() if k == 0]
            L.append('| %s | %s | %s |' % (s, fmt(med(walls), 'ms') if walls else
                                           ', '.join(sorted(set(r['status'] for r in sel('testcase', s, 'raycast', ok=False).values()))) or 'n/a',
                                           fmt(med(rss), 'mib')))
    missing = meta.get('raycast_missing')
    if missing:
        notes.insert(0, 'raycast lacked %s when this was measured: those figures are n/a.' % missing)
    if notes:
        L.append('')
        L.append('Notes:')
        L.append('')
        L += ['- ' + n for n in notes]
    text = '\n'.join(L) + '\n'
    with open(md_path, 'w', encoding='utf-8') as f:
        f.write(text)
    sys.stdout.write(text)


def machine():
    model, cpus, cores, tpc = None, os.cpu_count(), None, None
    try:
        out = subprocess.run(['lscpu'], capture_output=True, text=True).stdout
        for line in out.splitlines():
            k, _, v = line.partition(':')
            v = v.strip()
            if k == 'Model name' and not model:
                model = v
            elif k == 'CPU(s)':
                cpus = v
            elif k == 'Core(s) per socket':
                cores = int(v)
            elif k == 'Socket(s)':
                cores = (cores or 1) * int(v) if v.isdigit() else cores
            elif k == 'Thread(s) per core':
                tpc = v
    except (OSError, ValueError):
        pass
    if not model:
        for line in read('/proc/cpuinfo').splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    s = model or 'unknown CPU'
    if cores:
        s += ', %s cores (%s CPUs, %s thread(s) per core)' % (cores, cpus, tpc or '?')
    else:
        s += ', %s CPUs' % cpus
    return s


def compiler(cache):
    cxx, flags, btype = None, '', ''
    for line in read(cache).splitlines():
        if line.startswith('CMAKE_CXX_COMPILER:'):
            cxx = line.split('=', 1)[1]
        elif line.startswith('CMAKE_CXX_FLAGS_RELEASE:'):
            flags = line.split('=', 1)[1]
        elif line.startswith('CMAKE_BUILD_TYPE:'):
            btype = line.split('=', 1)[1]
    if not cxx:
        return 'compiler unknown (no CMakeCache.txt)'
    try:
        ver = subprocess.run([cxx, '--version'], capture_output=True, text=True).stdout.splitlines()[0]
        # '/usr/bin/c++' says only 'c++ (Debian 12.2.0-14) 12.2.0': name what it links to
        ver = os.path.basename(os.path.realpath(cxx)) + ' ' + ver.split(' ', 1)[1]
    except (OSError, IndexError):
        ver = cxx
    return '%s, CMake %s build (%s)' % (ver, btype or '?', flags.strip() or 'no extra flags')


def hit_share(bmp):
    """The share of pixels of a --normals image that are not black: the pixels
    whose ray hit something (a unit normal has a component of at least 0.577)."""
    data = open(bmp, 'rb').read()
    if data[:2] != b'BM' or int.from_bytes(data[28:30], 'little') != 24:
        die('%s: not a 24-bit BMP' % bmp)
    offset = int.from_bytes(data[10:14], 'little')
    width = int.from_bytes(data[18:22], 'little', signed=True)
    height = abs(int.from_bytes(data[22:26], 'little', signed=True))
    stride = (3 * width + 3) // 4 * 4
    hits = 0
    for y in range(height):
        row = data[offset + y * stride:offset + y * stride + 3 * width]
        hits += sum(1 for b, g, r in zip(row[0::3], row[1::3], row[2::3]) if b or g or r)
    return hits / (width * height)


def main():
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == 'prepare-scene':
        prepare_scene(*args)
    elif cmd == 'record':
        record(args)
    elif cmd == 'report':
        report(*args)
    elif cmd == 'machine':
        print(machine())
    elif cmd == 'compiler':
        print(compiler(args[0]))
    elif cmd == 'hit-share':
        print('%.4f' % hit_share(args[0]))
    elif cmd == 'elapsed-ms':   # T0 T1 ... pairs -> median ms
        xs = [(float(args[i + 1]) - float(args[i])) * 1000 for i in range(0, len(args), 2)]
        print('%.1f' % statistics.median(xs))
    else:
        die('internal: unknown helper command ' + cmd)


main()
PYEOF
py() { python3 -c "$HELPER" "$@"; }

if ((report_only)); then
    [[ -s $RAW ]] || die "no $RAW to report from; run without --report-only first"
    py report "$RAW" "$RESULTS"
    note "written $RESULTS"
    exit 0
fi

# ------------------------------------------------------------------ locations
SHARED_DIR=${SHARED_DIR:-$ROOT/../shared}
[[ -d $SHARED_DIR ]] || die "shared folder $SHARED_DIR not found (set SHARED_DIR)"
SHARED_DIR=$(cd "$SHARED_DIR" && pwd)
BENCH_SRC=$SHARED_DIR/bench
GEN_MESH=$SHARED_DIR/meshes/gen_mesh.py
ANCHOR_SRC=$SHARED_DIR/anchors/embree_bench.cpp
case $OUT in *[[:space:]]*) die "the build folder $OUT has whitespace in its path: scene files cannot name meshes there" ;; esac
mkdir -p "$OUT"/{meshes,scenes,logs,out}

# ------------------------------------------------------------------ what to measure
bench_all="bunny dragon igea synth1m synth4m"
if [[ -n $scenes_arg ]]; then
    requested=$scenes_arg
elif ((quick)); then
    requested="bunny dragon igea synth1m course"
else
    requested="$bench_all course"
fi
bench_scenes=() testcases=()
add_bench() { local s; for s in "${bench_scenes[@]}"; do [[ $s == "$1" ]] && return; done; bench_scenes+=("$1"); }
add_tc() { local s; for s in "${testcases[@]}"; do [[ $s == "$1" ]] && return; done; testcases+=("$1"); }
for name in $requested; do
    name=${name#bench_}; name=${name%.txt}
    if [[ $name == course ]]; then
        found=0
        for f in "$ROOT"/testcases/scene0[1-7]*.txt; do [[ -f $f ]] && { add_tc "$f"; found=1; }; done
        ((found)) || die "no course testcases in $ROOT/testcases"
    elif [[ $name == scene* ]]; then
        found=0
        for f in "$ROOT/testcases/$name"*.txt; do [[ -f $f ]] && { add_tc "$f"; found=1; }; done
        ((found)) || die "no testcase $ROOT/testcases/$name*.txt"
    elif [[ -f $BENCH_SRC/bench_$name.txt ]]; then
        add_bench "$name"
        if ((with512)) && [[ $name != *_512 && -f $BENCH_SRC/bench_${name}_512.txt ]]; then add_bench "${name}_512"; fi
    else
        avail=$(cd "$BENCH_SRC" 2>/dev/null && for f in bench_*.txt; do f=${f#bench_}; printf '%s ' "${f%.txt}"; done)
        die "unknown scene '$name' (bench scenes in $BENCH_SRC: ${avail:-none}; or 'course', scene01..scene07)"
    fi
done
((${#bench_scenes[@]} + ${#testcases[@]})) || die "no scenes selected"

# ------------------------------------------------------------------ tools
if [[ ! -x /usr/bin/time ]]; then
    note "/usr/bin/time missing: apt-get install -y time"
    if command -v apt-get >/dev/null && { apt-get install -y time >&2 || { apt-get update >&2 && apt-get install -y time >&2; }; }; then :; fi
fi
have_time=0
if [[ -x /usr/bin/time ]]; then have_time=1; else warn "no /usr/bin/time (install the 'time' package): peak RSS will be n/a"; fi
command -v timeout >/dev/null || die "coreutils' timeout is needed"

# ------------------------------------------------------------------ build raycast
if [[ -n ${RAYCAST:-} ]]; then
    do_build=0 RAYCAST_GIVEN=1
    RAYCAST=$(cd "$(dirname "$RAYCAST")" && pwd)/$(basename "$RAYCAST")
else
    RAYCAST=$BUILD/raycast
fi
if ((do_build)); then
    command -v cmake >/dev/null || die "cmake is needed (or pass --no-build)"
    note "building raycast (Release) in $BUILD, log $OUT/build.log"
    if ! (cd "$ROOT" && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2) >"$OUT/build.log" 2>&1; then
        tail -n 30 "$OUT/build.log" >&2
        die "the raycast build failed (full log: $OUT/build.log)"
    fi
fi
[[ -x $RAYCAST ]] || die "$RAYCAST not found (build it, or drop --no-build)"
# Measure a snapshot: build/ is shared with whoever is working on the tree, and a
# rebuild in the middle of the runs must not change the program under test.
cp "$RAYCAST" "$OUT/raycast.tmp" && mv "$OUT/raycast.tmp" "$OUT/raycast"
RAYCAST_SRC=$RAYCAST RAYCAST=$OUT/raycast

# Which of the options this run needs does this raycast have? The missing ones
# are left out, and the figures they would give are reported as n/a.
help_text=$("$RAYCAST" --help 2>&1 || true)
has() { [[ $help_text == *"$1"* ]]; }
rc_opts=() missing=()
if has --threads; then rc_opts+=(--threads "$THREADS"); else missing+=(--threads); fi
if has --accel; then rc_opts+=(--accel bvh); else missing+=(--accel); fi
if has --stats; then rc_opts+=(--stats); else missing+=(--stats); fi
rc_opts+=(--quiet)
if ((${#missing[@]})); then
    warn "this raycast has no ${missing[*]}: measuring without (see '$RAYCAST_SRC --help')"
    if [[ " ${missing[*]} " == *" --accel "* ]] && ((${#bench_scenes[@]})); then
        warn "no --accel: raycast may be brute force, bench scenes could each run into the ${RUN_TIMEOUT} s timeout"
    fi
fi
tc_opts=("${rc_opts[@]}")
for i in "${!tc_opts[@]}"; do [[ ${tc_opts[$i]} == --stats ]] && unset 'tc_opts[i]'; done
tc_opts=("${tc_opts[@]}")   # whole-process time of the plain command line: no --stats

# ------------------------------------------------------------------ build the Embree anchor
EMBREE=$OUT/embree_bench
# shellcheck disable=SC2054  # the commas are the anchor's list syntax
em_opts=(--quality medium --modes single,p16 --threads "$THREADS")
embree_note="not run"
if ((use_embree)) && ((${#bench_scenes[@]})); then
    [[ -f $ANCHOR_SRC ]] || die "no Embree anchor at $ANCHOR_SRC (pass --no-embree to measure raycast alone)"
    if [[ ! -f /usr/include/embree3/rtcore.h ]] && ! echo '#include <embree3/rtcore.h>' | "${CXX:-g++}" -E -x c++ - >/dev/null 2>&1; then
        note "embree3/rtcore.h missing: apt-get install -y libembree-dev"
        command -v apt-get >/dev/null || die "no apt-get: install Embree 3 (libembree-dev) by hand, or pass --no-embree"
        apt-get install -y libembree-dev >&2 || { apt-get update >&2 && apt-get install -y libembree-dev >&2; } ||
            die "could not install libembree-dev (pass --no-embree to measure raycast alone)"
    fi
    if [[ ! -x $EMBREE || $ANCHOR_SRC -nt $EMBREE ]]; then
        note "building the Embree anchor into $EMBREE (flags of $SHARED_DIR/anchors/build.sh)"
        "${CXX:-g++}" -O3 -march=native -std=c++17 -Wall -Wextra -o "$EMBREE" "$ANCHOR_SRC" -lembree3 -pthread \
            >"$OUT/embree_build.log" 2>&1 || { tail -n 30 "$OUT/embree_build.log" >&2; die "the Embree anchor did not build"; }
    fi
    # the anchor builds its BVH on every core unless told: give it as many threads as raycast
    if [[ $("$EMBREE" 2>&1 || true) == *--build-threads* ]]; then em_opts+=(--build-threads "$THREADS"); fi
    embree_note="${em_opts[*]}, built with -O3 -march=native"
else
    use_embree=0
fi

# ------------------------------------------------------------------ meshes and scene copies
declare -A scene_file
for s in "${bench_scenes[@]}"; do
    dst=$OUT/scenes/bench_$s.txt
    gens=$(cd "$BENCH_SRC" && py prepare-scene "$BENCH_SRC/bench_$s.txt" "$dst" "$OUT/meshes")
    while read -r n path; do
        [[ -n ${n:-} ]] || continue
        [[ -f $path ]] && continue   # another scene of this run generated it already
        note "generating $path ($n triangles requested): python3 $GEN_MESH $n ..."
        python3 "$GEN_MESH" "$n" "$path.tmp" >&2 || { rm -f "$path.tmp"; die "mesh generation failed"; }
        mv "$path.tmp" "$path"
    done <<<"$gens"
    scene_file[$s]=$dst
done
if ((prepare_only)); then
    note "prepared: raycast $RAYCAST, scenes in $OUT/scenes, meshes in $OUT/meshes$( ((use_embree)) && echo ", anchor $EMBREE")"
    exit 0
fi

# ------------------------------------------------------------------ measuring
git_desc="(not a git checkout)"
if [[ -n ${RAYCAST_GIVEN:-} ]]; then
    git_desc="binary $RAYCAST_SRC (given in \$RAYCAST)"
elif command -v git >/dev/null && git -C "$ROOT" rev-parse --short HEAD >/dev/null 2>&1; then
    git_desc="commit $(git -C "$ROOT" rev-parse --short HEAD)"
    [[ -n $(git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null) ]] && git_desc+=" with uncommitted changes"
fi
loadavg() { local a b c rest; read -r a b c rest </proc/loadavg && echo "$a $b $c"; }
rm -rf "$OUT/logs" && mkdir -p "$OUT/logs"   # this run's logs only: the raw lines point at them
{
    echo "# raycast benchmark, per-run figures (tests/bench/run.sh); every program's output is in the logged files"
    echo "# date: $(date -u)"
    echo "# machine: $(py machine)"
    echo "# compiler: $(py compiler "$(dirname "$RAYCAST_SRC")/CMakeCache.txt")"
    echo "# raycast: $git_desc, binary sha256 $(sha256sum "$RAYCAST" | cut -c1-12)"
    echo "# raycast_missing: ${missing[*]:-}"
    echo "# embree: $embree_note"
    echo "# threads: $THREADS"
    echo "# runs: $RUNS"
    echo "# testcase_runs: $TESTCASE_RUNS"
    echo "# timeout: $RUN_TIMEOUT"
    echo "# load_start: $(loadavg)"
    echo "# raycast_cmd: raycast ${rc_opts[*]} SCENE OUT.bmp"
    echo "# embree_cmd: embree_bench SCENE ${em_opts[*]}"
    echo "# testcase_cmd: raycast ${tc_opts[*]} SCENE OUT.bmp"
} >"$RAW"

trap 'echo; echo "run.sh: interrupted; the runs so far are in $RAW (tests/bench/run.sh --report-only tabulates them)" >&2; exit 130' INT TERM

failures=0
# measure LOG CWD CMD...: runs CMD under /usr/bin/time and timeout; sets RC, T0, T1.
measure() {
    local log=$1 cwd=$2; shift 2
    local wrap=()
    ((have_time)) && wrap=(/usr/bin/time -o "$log.time" -f %M)
    rm -f "$log.time"
    RC=0
    T0=$EPOCHREALTIME
    (cd "$cwd" && exec "${wrap[@]}" timeout -k 10 "$RUN_TIMEOUT" "$@") >"$log.out" 2>"$log.err" || RC=$?
    T1=$EPOCHREALTIME
}
# record SCENEFILE key=value...: appends the raw line of the last measure(), prints its summary
record() {
    local scenefile=$1; shift
    py record "$RAW" "$LOG" "$T0" "$T1" "$scenefile" "$@" rc="$RC"
    ((RC == 0)) || failures=$((failures + 1))
}
is_scaling() { [[ " $SCALING_SCENES " == *" $1 "* ]] && has --threads; }
# one_thread FROM TO: the options array FROM with its --threads value set to 1, into TO
one_thread() {
    local -n from=$1 to=$2
    to=("${from[@]}")
    local i
    for i in "${!to[@]}"; do [[ ${to[$i]} == --threads ]] && to[i+1]=1; done
    return 0
}
one_thread rc_opts t1_opts
one_thread em_opts em1_opts

for s in "${bench_scenes[@]}"; do
    sf=${scene_file[$s]}
    note "bench scene $s ($RUNS run$( ((RUNS > 1)) && echo s); $sf)"
    dead_rc=0 dead_em=0 dead_t1=0 dead_em1=0
    for ((k = 1; k <= RUNS; k++)); do
        if ((!dead_rc)); then
            LOG=$OUT/logs/$s.raycast-t$THREADS.$k
            printf '  %-12s run %d/%d  raycast -t%s  ' "$s" "$k" "$RUNS" "$THREADS" >&2
            measure "$LOG" "$OUT/scenes" "$RAYCAST" "${rc_opts[@]}" "$sf" "$OUT/out/$s.bmp"
            record "$sf" kind=bench scene="$s" prog=raycast threads="$THREADS" k="$k" >&2
            ((RC == 0)) || dead_rc=1   # a failing or hanging program fails the same way again: do not wait 5 times
        fi
        if ((use_embree && !dead_em)); then
            LOG=$OUT/logs/$s.embree.$k
            printf '  %-12s run %d/%d  embree      ' "$s" "$k" "$RUNS" >&2
            measure "$LOG" "$OUT/scenes" "$EMBREE" "$sf" "${em_opts[@]}"
            record "$sf" kind=bench scene="$s" prog=embree threads="$THREADS" k="$k" >&2
            ((RC == 0)) || dead_em=1
        fi
        if is_scaling "$s" && ((!dead_t1 && !dead_rc)); then
            LOG=$OUT/logs/$s.raycast-t1.$k
            printf '  %-12s run %d/%d  raycast -t1  ' "$s" "$k" "$RUNS" >&2
            measure "$LOG" "$OUT/scenes" "$RAYCAST" "${t1_opts[@]}" "$sf" "$OUT/out/$s.t1.bmp"
            record "$sf" kind=bench scene="$s" prog=raycast threads=1 k="$k" >&2
            ((RC == 0)) || dead_t1=1
        fi
        if is_scaling "$s" && ((use_embree && !dead_em && !dead_em1)); then
            # the anchor's own scaling on this machine, for comparison (its build keeps $THREADS threads)
            LOG=$OUT/logs/$s.embree-t1.$k
            printf '  %-12s run %d/%d  embree -t1   ' "$s" "$k" "$RUNS" >&2
            measure "$LOG" "$OUT/scenes" "$EMBREE" "$sf" "${em1_opts[@]}"
            record "$sf" kind=bench scene="$s" prog=embree threads=1 k="$k" >&2
            ((RC == 0)) || dead_em1=1
        fi
    done
    # Which share of the frame hits the mesh (one more run, not timed): the
    # frames differ, and a hit costs more than a miss wherever the tree is.
    if has --normals && ((!dead_rc)); then
        LOG=$OUT/logs/$s.normals
        measure "$LOG" "$OUT/scenes" "$RAYCAST" "${rc_opts[@]}" --normals "$OUT/out/$s.normals.bmp" "$sf" "$OUT/out/$s.bmp"
        if ((RC == 0)); then
            echo "kind=coverage scene=$s status=ok hit_share=$(py hit-share "$OUT/out/$s.normals.bmp")" >>"$RAW"
        else
            warn "$s: the --normals run failed (log $LOG.err): no hit share"
        fi
    fi
done

# The growth target compares two raycast scenes: measured on its own as well,
# the two run back to back (bunny k, synth4m k), no other program in between,
# so that the pair sees the same state of the machine.
if [[ -n ${scene_file[bunny]:-} && -n ${scene_file[synth4m]:-} ]]; then
    note "growth pairs: bunny and synth4m back to back ($RUNS pair$( ((RUNS > 1)) && echo s))"
    for ((k = 1; k <= RUNS; k++)); do
        for s in bunny synth4m; do
            LOG=$OUT/logs/$s.growth.$k
            printf '  %-12s pair %d/%d  raycast -t%s  ' "$s" "$k" "$RUNS" "$THREADS" >&2
            measure "$LOG" "$OUT/scenes" "$RAYCAST" "${rc_opts[@]}" "${scene_file[$s]}" "$OUT/out/$s.bmp"
            record "${scene_file[$s]}" kind=growth scene="$s" prog=raycast threads="$THREADS" k="$k" >&2
        done
    done
fi

if ((${#testcases[@]})); then
    # what starting any process costs here, measured the way the testcases are
    pairs=()
    for ((k = 1; k <= 11; k++)); do t0=$EPOCHREALTIME; /bin/true; pairs+=("$t0" "$EPOCHREALTIME"); done
    echo "# process_start_ms: $(py elapsed-ms "${pairs[@]}")" >>"$RAW"
    note "course testcases (1 warm-up run for the peak RSS + $TESTCASE_RUNS timed runs each, round robin)"
    declare -A tc_ok
    for f in "${testcases[@]}"; do
        name=$(basename "$f" .txt)
        LOG=$OUT/logs/$name.warmup
        printf '  %-20s warm-up  ' "$name" >&2
        measure "$LOG" "$(dirname "$f")" "$RAYCAST" "${tc_opts[@]}" "$f" "$OUT/out/$name.bmp"
        record "$f" kind=testcase scene="$name" prog=raycast k=0 >&2
        tc_ok[$name]=$((RC == 0))
    done
    for ((k = 1; k <= TESTCASE_RUNS; k++)); do
        line=""
        for f in "${testcases[@]}"; do
            name=$(basename "$f" .txt)
            ((tc_ok[$name])) || continue
            LOG=$OUT/logs/$name.$k
            # started directly (no /usr/bin/time, no timeout: they would add their own start-up
            # to a time of a few ms); the warm-up run above has shown that it terminates
            # and from the testcase's folder, entered before the clock starts: between T0 and
            # T1 there is only bash's fork and exec of raycast itself (no subshell, no dirname)
            RC=0
            cd "${f%/*}"
            T0=$EPOCHREALTIME
            "$RAYCAST" "${tc_opts[@]}" "$f" "$OUT/out/$name.bmp" >"$LOG.out" 2>"$LOG.err" || RC=$?
            T1=$EPOCHREALTIME
            cd "$ROOT"
            record "$f" kind=testcase scene="$name" prog=raycast k="$k" >/dev/null
            line+=" ${name%%_*}"
        done
        printf '  testcases run %d/%d:%s\n' "$k" "$TESTCASE_RUNS" "$line" >&2
    done
fi

trap - INT TERM
echo "# load_end: $(loadavg)" >>"$RAW"
echo >&2
note "results (also in $RESULTS; per-run figures in $RAW)"
echo
py report "$RAW" "$RESULTS"
if ((failures)); then
    warn "$failures run(s) failed or timed out: see the notes under the table"
    exit 1
fi
