#!/usr/bin/env python3
"""Independent check of PNG files' structure and pixels, with Python's zlib and Pillow,
decoders this project did not write.

Usage: check_png_stream.py MIN_IDAT_BYTES FILE.png [FILE.png ...]

For each file: the signature; every chunk's CRC-32 (zlib.crc32 over type and data); one
zlib stream across the IDAT chunks, at least MIN_IDAT_BYTES long, which zlib.decompress
inflates with its Adler-32 checksum verified, to exactly height rows of one filter-type
byte (0-4) and the row's samples; Pillow's decoding of the file. The files' pixels, read
by Pillow as 8-bit RGB, must be the same for all. Prints "ok" and exits 0, or prints what
is wrong and exits 1 (2 for a usage error).
"""

import struct
import sys
import zlib

from PIL import Image


def chunks(data):
    """The (type, payload, crc_ok) of each chunk after the signature."""
    at, found = 8, []
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind = data[at + 4 : at + 8]
        payload = data[at + 8 : at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length : at + 12 + length])
        found.append((kind, payload, zlib.crc32(kind + payload) == crc))
        at += 12 + length
    return found


def problems_of(path, min_idat):
    """What is wrong with the file at `path`, as a list of sentences."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return [f"{path}: not a PNG signature"]
    found = chunks(data)
    problems = [f"{path}: bad CRC in {k!r}" for k, _, ok in found if not ok]
    kinds = [k for k, _, _ in found]
    if kinds[0] != b"IHDR" or kinds[-1] != b"IEND":
        problems.append(f"{path}: chunks {kinds}")
    width, height, depth, colour = struct.unpack(">IIBB", found[0][1][:10])
    stream = b"".join(p for k, p, _ in found if k == b"IDAT")
    if len(stream) < min_idat:
        problems.append(f"{path}: {len(stream)} IDAT bytes, fewer than {min_idat}")
    try:
        raw = zlib.decompress(stream)
    except zlib.error as e:
        return problems + [f"{path}: zlib: {e}"]
    row = 1 + width * 3 * depth // 8
    if colour != 2 or len(raw) != height * row:
        problems.append(f"{path}: colour {colour}, {len(raw)} bytes for {height} rows of {row}")
    elif any(raw[y * row] > 4 for y in range(height)):
        problems.append(f"{path}: a filter type above 4")
    return problems


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    min_idat, paths = int(argv[1]), argv[2:]
    problems = [p for path in paths for p in problems_of(path, min_idat)]
    pixels = [Image.open(path).convert("RGB").tobytes() for path in paths]
    if any(p != pixels[0] for p in pixels):
        problems.append("the files' pixels differ")
    if problems:
        print("\n".join(problems))
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
