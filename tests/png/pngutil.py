"""PNG, PPM and BMP in Python's standard library only (zlib and a few lines
of filter undo): an implementation that shares no code with raycast's."""
import os
import struct
import tempfile
import zlib

SIGNATURE = b'\x89PNG\r\n\x1a\n'


def chunk(kind, data):
    return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data))


def chunks(png):
    """(type, data, offset) of each chunk; the CRCs checked."""
    assert png[:8] == SIGNATURE, 'no PNG signature'
    at, out = 8, []
    while at < len(png):
        length, = struct.unpack('>I', png[at:at + 4])
        kind, data = png[at + 4:at + 8], png[at + 8:at + 8 + length]
        crc, = struct.unpack('>I', png[at + 8 + length:at + 12 + length])
        assert crc == zlib.crc32(kind + data), 'bad CRC in %r' % kind
        out.append((kind, data, at))
        at += 12 + length
    return out


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else b if pb <= pc else c


def predict(kind, a, b, c):
    if kind == 0:
        return 0
    if kind == 1:
        return a
    if kind == 2:
        return b
    if kind == 3:
        return (a + b) // 2
    return paeth(a, b, c)


def decode_png(png):
    """(width, height, RGB bytes top row first) of an 8-bit RGB or RGBA PNG."""
    parts = chunks(png)
    width, height, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB', parts[0][1])
    assert parts[0][0] == b'IHDR' and depth == 8 and colour in (2, 6) and interlace == 0
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(b''.join(d for k, d, _ in parts if k == b'IDAT'))
    stride = width * bpp
    assert len(raw) == height * (stride + 1)
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            line[i] = (line[i] + predict(kind, a, b, c)) & 255
        rows.append(bytes(line) if bpp == 3 else bytes(v for x in range(width) for v in line[4 * x:4 * x + 3]))
        prev = line
    return width, height, b''.join(rows)


def encode_png(width, height, rgb, level=9, alpha=False):
    """Rows filtered 0, 1, 2, 3, 4 in turn, compressed by Python's zlib."""
    bpp, stride = (4 if alpha else 3), width * (4 if alpha else 3)
    pixels = rgb if not alpha else b''.join(rgb[3 * i:3 * i + 3] + b'\x80' for i in range(width * height))
    raw, prev = bytearray(), bytes(stride)
    for y in range(height):
        line, kind = pixels[y * stride:(y + 1) * stride], y % 5
        raw.append(kind)
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            raw.append((line[i] - predict(kind, a, b, c)) & 255)
        prev = line
    header = struct.pack('>IIBBBBB', width, height, 8, 6 if alpha else 2, 0, 0, 0)
    return SIGNATURE + chunk(b'IHDR', header) + chunk(b'tEXt', b'Software\x00Python zlib') + \
        chunk(b'IDAT', zlib.compress(bytes(raw), level)) + chunk(b'IEND', b'')


def decode_bmp(bmp):
    """(width, height, RGB bytes top row first) of a bottom-up 24-bit BMP."""
    offset, = struct.unpack('<I', bmp[10:14])
    width, height = struct.unpack('<ii', bmp[18:26])
    assert bmp[:2] == b'BM' and struct.unpack('<H', bmp[28:30])[0] == 24 and height > 0
    stride = (3 * width + 3) // 4 * 4
    rows = []
    for y in range(height - 1, -1, -1):
        row = bmp[offset + y * stride:offset + y * stride + 3 * width]
        rows.append(bytes(v for x in range(width) for v in (row[3 * x + 2], row[3 * x + 1], row[3 * x])))
    return width, height, b''.join(rows)


def decode_ppm(ppm):
    """(width, height, RGB bytes) of a P6 PPM without comments, maxval 255."""
    fields = ppm.split(maxsplit=4)
    assert fields[0] == b'P6' and fields[3] == b'255'
    width, height = int(fields[1]), int(fields[2])
    return width, height, ppm[len(ppm) - 3 * width * height:]


def run_checks(work, check, label):
    """check(folder) -> failures, in a scratch folder under work that is removed; prints them; exit status."""
    os.makedirs(work, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=work) as folder:
        failures = check(folder)
    for f in failures:
        print('FAIL', f)
    print('%s: %d failures' % (label, len(failures)))
    return 1 if failures else 0
