#!/usr/bin/env python3
"""Checks that a PNG is not blank: more than a given fraction of its pixels are non-white.

Usage: png_nonblank.py <file.png> [min_fraction=0.01]

Decodes the PNG with the standard library only (struct + zlib): 8-bit greyscale, RGB, palette,
grey+alpha or RGBA, non-interlaced, all five row filters. A pixel is non-white when any colour
channel is below 245 (and, with alpha, it is not fully transparent). Exit 0 when the fraction of
non-white pixels exceeds min_fraction, 1 otherwise or when the file cannot be decoded.
"""
import struct
import sys
import zlib

CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def decode(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    pos, idat, palette, header = 8, [], None, None
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"PLTE":
            palette = body
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError("no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in CHANNELS or interlace != 0:
        raise ValueError(f"unsupported PNG: bit depth {depth}, colour type {colour}, interlace {interlace}")
    bpp = CHANNELS[colour]
    stride = width * bpp
    raw = zlib.decompress(b"".join(idat))
    if len(raw) != height * (stride + 1):
        raise ValueError(f"image data is {len(raw)} bytes, expected {height * (stride + 1)}")
    rows, prev = [], bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ftype == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 0xFF
        elif ftype == 2:
            line = bytearray((a + b) & 0xFF for a, b in zip(line, prev))
        elif ftype == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 0xFF
        elif ftype == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
        elif ftype != 0:
            raise ValueError(f"row {y}: unknown filter type {ftype}")
        rows.append(line)
        prev = line
    return width, height, colour, bpp, palette, rows


def non_white_fraction(width, height, colour, bpp, palette, rows):
    threshold = 245
    count = 0
    for line in rows:
        if colour == 3:
            line = bytearray(b for i in line for b in palette[3 * i:3 * i + 3])
            step = 3
        else:
            step = bpp
        if min(line) >= threshold:  # an all-white row (alpha bytes are >= threshold when opaque)
            continue
        for x in range(0, len(line), step):
            if colour in (4, 6) and line[x + step - 1] == 0:
                continue  # fully transparent
            colour_bytes = line[x:x + (1 if colour in (0, 4) else 3)]
            if min(colour_bytes) < threshold:
                count += 1
    return count / float(width * height)


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__)
        return 2
    path = sys.argv[1]
    minimum = float(sys.argv[2]) if len(sys.argv) == 3 else 0.01
    try:
        image = decode(path)
    except (OSError, ValueError, zlib.error, struct.error) as e:
        print(f"FAIL: {path}: {e}")
        return 1
    fraction = non_white_fraction(*image)
    width, height = image[0], image[1]
    print(f"png: {path}: {width}x{height}, {100 * fraction:.2f}% non-white pixels (need > {100 * minimum:.2f}%)")
    if fraction <= minimum:
        print(f"FAIL: {path} is blank")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
