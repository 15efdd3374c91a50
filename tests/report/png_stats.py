#!/usr/bin/env python3
"""Pixel statistics of Chromium screenshots without third-party modules (PNG decoded with zlib).

  png_stats.py variance A.png [x,y,w,h]          luminance variance (of the rectangle)
  png_stats.py diff A.png B.png [x,y,w,h]        fraction of pixels that differ (> 24 levels)
"""
import struct
import sys
import zlib


def decode(path):
    """Returns (width, height, rows) with rows as bytearrays of RGB(A) bytes."""
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise SystemExit(f'{path}: not a PNG')
    pos, idat, width = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b'IHDR':
            width, height, depth, color, _, _, interlace = struct.unpack('>IIBBBBB', chunk)
            if depth != 8 or color not in (2, 6) or interlace:
                raise SystemExit(f'{path}: unsupported PNG (depth {depth}, colour {color})')
            bpp = 3 if color == 2 else 4
        elif kind == b'IDAT':
            idat.append(chunk)
        elif kind == b'IEND':
            break
    raw = zlib.decompress(b''.join(idat))
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif f == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif f == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def pixels(img, rect):
    width, height, bpp, rows = img
    x0, y0, w, h = rect if rect else (0, 0, width, height)
    for y in range(max(0, y0), min(height, y0 + h), 2):
        row = rows[y]
        for x in range(max(0, x0), min(width, x0 + w), 2):
            i = x * bpp
            yield 0.299 * row[i] + 0.587 * row[i + 1] + 0.114 * row[i + 2]


def main(argv):
    rect = None
    if len(argv) > 2 and ',' in argv[-1]:
        rect = tuple(int(float(v)) for v in argv[-1].split(','))
        argv = argv[:-1]
    if argv[1] == 'variance':
        vals = list(pixels(decode(argv[2]), rect))
        mean = sum(vals) / len(vals)
        print(f'{sum((v - mean) ** 2 for v in vals) / len(vals):.1f}')
    elif argv[1] == 'diff':
        a = list(pixels(decode(argv[2]), rect))
        b = list(pixels(decode(argv[3]), rect))
        print(f'{sum(1 for u, v in zip(a, b) if abs(u - v) > 24) / max(1, len(a)):.5f}')
    else:
        raise SystemExit(__doc__)


if __name__ == '__main__':
    main(sys.argv)
