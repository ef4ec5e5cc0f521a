#!/usr/bin/env python3
"""Benchmark (not a test): raycast's PNG size and encode time.

Renders the 7 course testcases (testcases/scene0[1-7]*.txt) and the bunny
bench scene at 1920x1080 to PNG and to BMP, and compares

  * the PNG's size with what libpng gives at its default level: always
    Python's zlib at level 6 over the very rows raycast filtered (the same
    filter choice, so that column isolates the DEFLATE encoder), and, when a
    real ImageMagick is installed, `convert x.bmp -strip PNG24:x.png` (libpng
    writing 8-bit RGB as raycast does: zlib level 6, libpng's filter choice)
    and plain `convert x.bmp -strip x.png` (which writes a palette image
    when there are at most 256 colours; raycast writes RGB only); and whether
    ImageMagick reads raycast's PNG back to the BMP's pixels (`convert
    x.png y.bmp`, then `raycast diff y.bmp x.bmp`);
  * the encode time (--stats write_s of the PNG run minus that of the BMP run,
    medians of RUNS runs) with the render time (render_s).

    tests/bench/png_size.py [RAYCAST] [BENCH_DIR] [RUNS]
    (defaults: build/raycast, /work/shared/bench, 5)

Prints the Markdown table of docs/PERFORMANCE.md's PNG section.
"""
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import zlib

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'png'))
import pngutil  # noqa: E402

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))


def stats_of(raycast, scene, out):
    result = subprocess.run([raycast, '--stats', '--quiet', scene, out], capture_output=True, text=True, check=True)
    keys = dict(line.split(': ', 1) for line in result.stderr.splitlines() if ': ' in line)
    return float(keys['render_s']), float(keys['write_s'])


def real_imagemagick():
    convert = shutil.which('convert')
    if not convert:
        return None
    with open(convert, 'rb') as f:
        if b'Stands in for ImageMagick' in f.read(4096) and not os.path.exists('/usr/bin/convert'):
            return None
    return convert


def main():
    raycast = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, 'build', 'raycast')
    bench = sys.argv[2] if len(sys.argv) > 2 else '/work/shared/bench'
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    scenes = sorted(os.path.join(ROOT, 'testcases', f) for f in os.listdir(os.path.join(ROOT, 'testcases'))
                    if f.startswith(('scene01', 'scene02', 'scene03', 'scene04', 'scene05', 'scene06', 'scene07')))
    scenes.append(os.path.join(bench, 'bench_bunny.txt'))
    convert = real_imagemagick()
    folder = tempfile.mkdtemp()
    print('| scene | pixels | raycast PNG | zlib -6, same filters | ratio | libpng RGB | ratio '
          '| convert default | ratio | ImageMagick reads | encode s | render s |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|')
    try:
        for scene in scenes:
            name = os.path.basename(scene)[:-4]
            png, bmp = os.path.join(folder, name + '.png'), os.path.join(folder, name + '.bmp')
            png_runs = [stats_of(raycast, scene, png) for _ in range(runs)]
            bmp_runs = [stats_of(raycast, scene, bmp) for _ in range(runs)]
            render = statistics.median(r for r, _ in png_runs + bmp_runs)
            encode = statistics.median(w for _, w in png_runs) - statistics.median(w for _, w in bmp_runs)
            with open(png, 'rb') as f:
                data = f.read()
            width, height, _ = pngutil.decode_png(data)
            rows = zlib.decompress(b''.join(d for k, d, _ in pngutil.chunks(data) if k == b'IDAT'))
            overhead = 8 + 25 + 12 + 12  # signature, IHDR, one IDAT's frame, IEND
            reference = overhead + len(zlib.compress(rows, 6))
            magick = ['-', '-', '-', '-', '-']
            if convert:
                back = os.path.join(folder, name + '.back.bmp')
                subprocess.run([convert, png, back], check=True)
                same = subprocess.run([raycast, 'diff', back, bmp], capture_output=True).returncode == 0
                magick[4] = 'same pixels' if same else 'DIFFERENT'

                for k, prefix in enumerate(('PNG24:', '')):
                    ref = os.path.join(folder, name + '.im.png')
                    subprocess.run([convert, bmp, '-strip', prefix + ref], check=True)
                    magick[2 * k:2 * k + 2] = [os.path.getsize(ref), '%.2f' % (len(data) / os.path.getsize(ref))]
            print('| %s | %dx%d | %d | %d | %.2f | %s | %s | %s | %s | %s | %.3f | %.3f |' %
                  ((name, width, height, len(data), reference, len(data) / reference) + tuple(magick) +
                   (encode, render)))
    finally:
        shutil.rmtree(folder)


if __name__ == '__main__':
    main()
