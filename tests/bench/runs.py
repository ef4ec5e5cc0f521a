#!/usr/bin/env python3
"""What tests/bench/run.sh needs while it measures, standard library only:

    runs.py prepare SRC DST MESH_CACHE [DIR]   copy a scene, its obj_file paths made absolute
    runs.py record RAW LOG T0 T1 SCENE key=value...   append one run's raw line (report.py's format)
    runs.py hit-share IMAGE.bmp                the share of a --normals image's pixels that hit
    runs.py header CMAKECACHE                  '# machine: ...' and '# compiler: ...' lines
"""
import os
import re
import subprocess
import sys

OBJ_RE = re.compile(r'(\bobj_file\s+)(\S+)')
SYNTH_RE = re.compile(r'^synth_(\d+)([kKmM]?)\.obj$')
STAT_RE = re.compile(r'^\s*([A-Za-z_][\w.]*)\s*:\s*(\S+)(?:\s+\S+)?\s*$')


def die(msg):
    sys.stderr.write('run.sh: error: %s\n' % msg)
    sys.exit(2)


def read(path):
    try:
        with open(path, encoding='utf-8', errors='replace') as f:
            return f.read()
    except OSError:
        return ''


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def resolve_mesh(scene, ref, extra_dir=None):
    """obj_file as raycast reads it (the scene's folder), then from extra_dir and the cwd."""
    if os.path.isabs(ref):
        return ref if os.path.isfile(ref) else None
    for base in (os.path.dirname(os.path.abspath(scene)), extra_dir, os.getcwd()):
        if base and os.path.isfile(os.path.join(base, ref)):
            return os.path.normpath(os.path.join(base, ref))
    return None


def prepare(src, dst, cache, extra_dir=None):
    """Writes DST, SRC with absolute obj_file paths; prints 'N PATH' for each synthetic
    mesh (synth_1m.obj, ...) that is not there yet and must be generated into the cache."""
    todo = []

    def absolute(m):
        ref = m.group(2)
        path = resolve_mesh(src, ref, extra_dir)
        if path is None:
            s = SYNTH_RE.match(os.path.basename(ref))
            if not s:
                die('%s: mesh %s not found' % (src, ref))
            path = os.path.join(cache, os.path.basename(ref))
            n = int(s.group(1)) * {'': 1, 'k': 1000, 'm': 1000000}[s.group(2).lower()]
            if not os.path.isfile(path) and (n, path) not in todo:
                todo.append((n, path))
        if re.search(r'\s', path):
            die('mesh path with whitespace cannot go in a scene file: %s' % path)
        return m.group(1) + path

    with open(src, encoding='utf-8') as f:
        text = OBJ_RE.sub(absolute, f.read())
    with open(dst + '.tmp', 'w', encoding='utf-8', newline='\n') as f:
        f.write(text)
    os.replace(dst + '.tmp', dst)
    for n, path in todo:
        print(n, path)


def mesh_bytes(scene):
    paths = [resolve_mesh(scene, m.group(2)) for m in OBJ_RE.finditer(read(scene))]
    return sum(os.path.getsize(p) for p in paths) if paths and None not in paths else None


def parse_raycast(err):
    stats = {}
    for line in err.splitlines():
        m = STAT_RE.match(line)
        if m and m.group(1) not in ('raycast', 'usage', 'error', 'warning'):
            stats[m.group(1)] = m.group(2)
    # rays / render_s at full precision: raycast rounds mrays_per_s, to 0.000 on a tiny image
    if num(stats.get('rays')) and num(stats.get('render_s')):
        stats['mrays'] = '%.6g' % (num(stats['rays']) / num(stats['render_s']) / 1e6)
    return stats


def parse_embree(out):
    f = {}
    for line in out.splitlines():
        if line.startswith('embree ') and 'embree_version' not in f:
            f['embree_version'] = line.split()[1]
        # "[medium] build: median ... (3 builds, all: 878.3 581.0 576.5 )": the first build is the one a
        # process that builds once pays (its memory fresh); the later ones reuse pages the first touched.
        if line.startswith('[medium] build:') and 'all:' in line:
            builds = line.split('all:', 1)[1].split(')', 1)[0].split()
            if builds and num(builds[0]) is not None:
                f['build_first_ms'] = builds[0]
        if not line.startswith('RESULT '):
            continue
        kv = dict(t.split('=', 1) for t in line.split()[1:] if '=' in t)
        kind, medium = kv.get('kind'), kv.get('quality') == 'medium'
        if kind == 'scene':
            f['triangles'] = kv.get('triangles')
            if num(kv.get('parse_ms')) is not None:
                f['parse_s'] = '%.4f' % (num(kv['parse_ms']) / 1000)
        elif kind == 'build' and medium:
            f['build_ms'] = kv.get('build_ms_median')
        elif kind == 'trace' and medium:
            f[kv.get('mode', '?') + '_ms'] = kv.get('ms_median')
            f[kv.get('mode', '?') + '_mrays'] = kv.get('mrays_median')
    return {k: v for k, v in f.items() if v is not None}


def record(raw, log, t0, t1, scene, *pairs):
    """One raw line for the run whose output is in LOG.out/.err/.time; prints a summary."""
    fields = dict(a.split('=', 1) for a in pairs)
    rc = int(fields.get('rc', '0'))
    fields['status'] = 'ok' if rc == 0 else 'timeout' if rc in (124, 137) else 'fail'
    fields['wall_s'] = '%.4f' % (float(t1) - float(t0))
    rss = [line for line in read(log + '.time').split() if line.isdigit()]
    if rss:
        fields['rss_mib'] = '%.1f' % (int(rss[-1]) / 1024)
    if mesh_bytes(scene):
        fields['mesh_bytes'] = str(mesh_bytes(scene))
    parsed = parse_embree(read(log + '.out')) if fields.get('prog') == 'embree' else parse_raycast(read(log + '.err'))
    for k, v in parsed.items():
        fields.setdefault(k if k not in fields else fields['prog'] + '_' + k, re.sub(r'\s', '_', v))
    fields['log'] = log
    with open(raw, 'a', encoding='utf-8') as f:
        f.write(' '.join('%s=%s' % kv for kv in fields.items()) + '\n')
    g = fields.get
    if fields['status'] != 'ok':
        msg = '%s (exit %d), see %s.err' % (fields['status'].upper(), rc, log)
    elif g('prog') == 'embree':
        msg = 'build %s ms, 1-ray %s, 16-ray %s Mrays/s' % (g('build_ms', '?'), g('single_mrays', '?'), g('p16_mrays', '?'))
    elif 'render_s' in fields:
        msg = 'parse %s s, build %s s, render %s s, %s Mrays/s' % (
            g('parse_s', '?'), g('build_s', '?'), g('render_s'), g('mrays', '?'))
    else:
        msg = 'ok'
    print('%s, wall %s s%s' % (msg, fields['wall_s'], ', peak RSS %s MiB' % g('rss_mib') if 'rss_mib' in fields else ''))


def hit_share(bmp):
    """The share of a --normals image's pixels that are not black: those whose ray hit
    (a unit normal has a component of at least 0.577)."""
    with open(bmp, 'rb') as f:
        data = f.read()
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
    print('%.4f' % (hits / (width * height)))


def header(cmake_cache):
    """The machine (lscpu's model name, the CPU count) and the compiler of the build."""
    lscpu = subprocess.run(['lscpu'], capture_output=True, text=True, check=False).stdout if os.path.exists(
        '/usr/bin/lscpu') else ''
    model = next((line.split(':', 1)[1].strip() for line in lscpu.splitlines() if line.startswith('Model name')),
                 'unknown CPU')
    print('# machine: %s, %s CPUs' % (model, os.cpu_count()))
    cache = dict(line.split('=', 1) for line in read(cmake_cache).splitlines() if '=' in line and ':' in line)
    cxx = cache.get('CMAKE_CXX_COMPILER:FILEPATH') or cache.get('CMAKE_CXX_COMPILER:STRING')
    if not cxx:
        print('# compiler: unknown (no CMakeCache.txt)')
        return
    version = subprocess.run([cxx, '--version'], capture_output=True, text=True, check=False).stdout.split('\n')[0]
    print('# compiler: %s, CMake %s build (%s)' % (version, cache.get('CMAKE_BUILD_TYPE:STRING', '?'),
                                                 cache.get('CMAKE_CXX_FLAGS_RELEASE:STRING', '').strip()))


if __name__ == '__main__':
    commands = {'prepare': prepare, 'record': record, 'hit-share': hit_share, 'header': header}
    if len(sys.argv) < 2 or sys.argv[1] not in commands:
        die('runs.py: the command is one of ' + ', '.join(commands))
    commands[sys.argv[1]](*sys.argv[2:])
