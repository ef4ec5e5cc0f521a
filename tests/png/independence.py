"""Independence: raycast's PNG and PPM of a course testcase decode, by
Python's zlib and the few lines of pngutil.py, to exactly the pixels of its
BMP; a PNG (RGB and RGBA, all five filters) and a commented PPM written here
are read by `raycast diff` as equal to the BMP.

    python3 independence.py RAYCAST SCENE.txt WORK_DIR
"""
import os
import subprocess
import sys

import pngutil


def main():
    raycast, scene, work = sys.argv[1:4]
    name = os.path.basename(scene)[:-4]
    return pngutil.run_checks(work, lambda folder: check_scene(raycast, scene, os.path.join(folder, name)), scene)


def render(raycast, scene, out):
    result = subprocess.run([raycast, '--quiet', scene, out], capture_output=True, timeout=120)
    assert result.returncode == 0, '%s %s: exit %d %s' % (scene, out, result.returncode, result.stderr)
    with open(out, 'rb') as f:
        return f.read()


def same_by_diff(raycast, a, b):
    result = subprocess.run([raycast, 'diff', a, b], capture_output=True, text=True, timeout=60)
    return result.returncode == 0 and 'max_difference: 0\n' in result.stdout


def check_scene(raycast, scene, base):
    name = os.path.basename(base)
    bmp = pngutil.decode_bmp(render(raycast, scene, base + '.bmp'))
    png_bytes = render(raycast, scene, base + '.png')
    failures = []
    if pngutil.decode_png(png_bytes) != bmp:
        failures.append(name + ': raycast PNG pixels differ from the BMP')
    parts = pngutil.chunks(png_bytes)
    stream = b''.join(d for k, d, _ in parts if k == b'IDAT')
    if (stream[2] >> 1) & 3 == 0 or len(stream) * 2 > len(bmp[2]):
        failures.append(name + ': raycast PNG is not compressed (first block stored, or over half the raw size)')
    if pngutil.decode_ppm(render(raycast, scene, base + '.ppm')) != bmp:
        failures.append(name + ': raycast PPM pixels differ from the BMP')
    width, height, rgb = bmp
    for suffix, data in (('.py.png', pngutil.encode_png(width, height, rgb)),
                         ('.py-rgba.png', pngutil.encode_png(width, height, rgb, level=1, alpha=True)),
                         ('.py.ppm', b'P6\n# by Python\n%d %d\n# maxval next\n255\n' % (width, height) + rgb)):
        with open(base + suffix, 'wb') as f:
            f.write(data)
        if not same_by_diff(raycast, base + suffix, base + '.bmp'):
            failures.append(name + ': raycast diff does not read ' + suffix + ' as equal to the BMP')
    return failures


if __name__ == '__main__':
    sys.exit(main())
