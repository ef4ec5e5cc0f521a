"""Hostile PNG and PPM files for `raycast diff`: each must end with exit 2 and
its own message, under an address-space limit far below what the claimed
sizes would need (so nothing is allocated from a claimed size).

    python3 hostile.py RAYCAST WORK_DIR [--no-memory-limit]
"""
import os
import resource
import struct
import subprocess
import sys
import zlib

import pngutil

MEMORY_LIMIT = 512 << 20  # bytes of address space; a 2^28-pixel RGBA image alone needs 1 GiB


class Bits:
    """A DEFLATE bit stream: fields least significant bit first, Huffman codes most significant first."""

    def __init__(self):
        self.value, self.count = 0, 0

    def put(self, value, bits):
        self.value |= value << self.count
        self.count += bits
        return self

    def code(self, code, bits):
        return self.put(int(format(code, '0%db' % bits)[::-1], 2), bits)

    def bytes(self):
        return self.value.to_bytes((self.count + 7) // 8, 'little')


def zlib_of(deflate, data_for_adler=b''):
    return b'\x78\x9c' + deflate + struct.pack('>I', zlib.adler32(data_for_adler))


def png(width, height, stream, colour=2, depth=8, interlace=0, extra=b''):
    header = struct.pack('>IIBBBBB', width, height, depth, colour, 0, 0, interlace)
    return pngutil.SIGNATURE + pngutil.chunk(b'IHDR', header) + extra + pngutil.chunk(b'IDAT', stream) + \
        pngutil.chunk(b'IEND', b'')


def cases():
    good = pngutil.encode_png(4, 3, bytes(range(36)))
    parts = pngutil.chunks(good)
    # Truncated at the start, middle and end of every chunk.
    for kind, data, at in parts:
        for cut, where in ((at, 'before'), (at + 8 + len(data) // 2, 'inside'), (at + 11 + len(data), 'at the CRC of')):
            yield 'cut %s %s' % (where, kind.decode()), good[:cut], ('ends before IEND', 'truncated', 'ends early')
    for kind, data, at in parts:
        bad = bytearray(good)
        bad[at + 8 + len(data)] ^= 0x40
        yield 'bad CRC of ' + kind.decode(), bytes(bad), ('fails its CRC',)
    raw = b'\0' + bytes(12)
    yield 'bad zlib header check', png(4, 1, b'\x78\x9d' + zlib.compress(raw)[2:]), ('header check fails',)
    yield 'not DEFLATE', png(4, 1, b'\x79\x9c' + zlib.compress(raw)[2:]), ('not DEFLATE',)
    yield 'bad Adler-32', png(4, 1, zlib.compress(raw)[:-1] + b'\0'), ('Adler-32',)
    yield '100000x100000 pixels', png(100000, 100000, zlib.compress(b'\0')), ('more than the limit of 2^28',)
    yield '16384x16384 RGBA in a few bytes', png(16384, 16384, zlib.compress(b'\0' * 1000), colour=6), \
        ('holds 1000 bytes',)
    # Dynamic block: 19 code-length codes all of length 1 (over-subscribed).
    over = Bits().put(1, 1).put(2, 2).put(0, 5).put(0, 5).put(15, 4)
    for _ in range(19):
        over.put(1, 3)
    yield 'over-subscribed code-length code', png(4, 1, zlib_of(over.bytes())), ('over-subscribed code-length',)
    # Dynamic block whose literal/length code is two codes of 2 bits (incomplete):
    # the code-length code has symbols 0 and 2, one bit each (2 is 16th in the order).
    incomplete = Bits().put(1, 1).put(2, 2).put(0, 5).put(0, 5).put(16 - 4, 4)
    for i in range(16):
        incomplete.put(1 if i in (3, 15) else 0, 3)
    for s in range(258):  # 257 literal/length lengths, then one distance length
        incomplete.code(1 if s in (0, 256) else 0, 1)
    yield 'incomplete literal/length code', png(4, 1, zlib_of(incomplete.bytes())), ('incomplete literal/length',)
    # Fixed block starting with a match: length 3 (code 257), distance 1 (code 0).
    before = Bits().put(1, 1).put(1, 2).code(1, 7).code(0, 5).code(0, 7)
    yield 'distance before the start', png(4, 1, zlib_of(before.bytes())), ('before the start',)
    yield 'reserved block type', png(4, 1, zlib_of(Bits().put(1, 1).put(3, 2).bytes())), ('reserved type',)
    yield 'zlib bomb', png(64, 64, zlib.compress(b'\0' * 4_000_000, 9)), ('more than the 12352 bytes',)
    yield 'too little data', png(64, 64, zlib.compress(b'\0' * 100)), ('holds 100 bytes',)
    yield 'filter type 5', png(1, 1, zlib.compress(b'\x05abc')), ('filter type above 4',)
    yield '16-bit', png(1, 1, zlib.compress(bytes(7)), depth=16), ('16-bit samples unsupported',)
    yield 'palette', png(1, 1, zlib.compress(bytes(2)), colour=3), ('colour type 3 unsupported',)
    yield 'interlaced', png(1, 1, zlib.compress(bytes(4)), interlace=1), ('interlaced',)
    yield 'unknown critical chunk', png(1, 1, zlib.compress(bytes(4)), extra=pngutil.chunk(b'ABCD', b'')), \
        ("critical chunk 'ABCD'",)
    yield 'IDAT before IHDR', pngutil.SIGNATURE + pngutil.chunk(b'IDAT', b''), ('first chunk is not IHDR',)
    yield 'PPM 100000x100000', b'P6\n100000 100000\n255\n\0\0\0', ('more than the limit of 2^28',)
    yield 'PPM maxval 65535', b'P6\n1 1\n65535\n\0\0\0\0\0\0', ('maximum value 65535 unsupported',)
    yield 'PPM truncated', b'P6\n# c\n2 2\n255\n' + bytes(11), ('truncated pixel data',)
    yield 'PPM without a height', b'P6\n2 x\n255\n', ('no valid height',)
    yield 'PPM ASCII', b'P3\n1 1\n255\n0 0 0\n', ('not a BMP, PNG or PPM',)


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_all(raycast, folder, limit):
    reference = os.path.join(folder, 'reference.ppm')
    with open(reference, 'wb') as f:
        f.write(b'P6\n1 1\n255\n\0\0\0')
    failures = []
    for name, data, expected in cases():
        path = os.path.join(folder, 'hostile.png')
        with open(path, 'wb') as f:
            f.write(data)
        result = subprocess.run([raycast, 'diff', path, reference], capture_output=True, text=True, timeout=60,
                                preexec_fn=limit_memory if limit else None)
        if result.returncode != 2 or not any(e in result.stderr for e in expected) or result.stdout:
            failures.append('%s (%d bytes): exit %d, stderr %r, expected exit 2 and one of %r' %
                            (name, len(data), result.returncode, result.stderr.strip(), expected))
    return failures


def main():
    raycast, work = sys.argv[1:3]
    limit = '--no-memory-limit' not in sys.argv
    return pngutil.run_checks(work, lambda folder: run_all(raycast, folder, limit),
                              '%d hostile files' % len(list(cases())))

if __name__ == '__main__':
    sys.exit(main())
