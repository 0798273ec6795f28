#!/usr/bin/env python3
"""Independent check of an animated GIF with Pillow, a decoder this project did not write.

Usage: check_gif.py FILE.gif WIDTH HEIGHT FRAMES DELAY_MS LOOP

LOOP is the NETSCAPE2.0 loop count Pillow should report: 0 for "loop forever", n > 0 for
n extra plays, or "none" for a file without the loop extension (plays once).

Checks the format, size, loop count, number of frames and every frame's duration. Prints
"ok" and exits 0, or prints each difference (or why the file cannot be read) and exits 1
(2 for a usage error).
"""

import sys

from PIL import Image


def parse_args(argv):
    """The expected values from the command line, or None on bad usage."""
    if len(argv) != 7:
        return None
    try:
        width, height, frames, delay_ms = (int(a) for a in argv[2:6])
        loop = None if argv[6].lower() == "none" else int(argv[6])
    except ValueError:
        return None
    return argv[1], (width, height), frames, delay_ms, loop


def check(path, size, frames, delay_ms, loop):
    """Every difference between the GIF at `path` and the expectation, as messages."""
    try:
        return differences(path, size, frames, delay_ms, loop)
    except OSError as error:  # includes Pillow's UnidentifiedImageError
        return [f"cannot read {path}: {error}"]


def differences(path, size, frames, delay_ms, loop):
    """Every way the readable image at `path` differs from the expectation."""
    found = []
    with Image.open(path) as image:
        if image.format != "GIF":
            return [f"format is {image.format}, not GIF"]
        if image.size != size:
            found.append(f"size is {image.size[0]}x{image.size[1]}, expected {size[0]}x{size[1]}")
        got_loop = image.info.get("loop")
        if got_loop != loop:
            found.append(f"loop is {got_loop}, expected {loop}")
        n_frames = getattr(image, "n_frames", 1)
        if n_frames != frames:
            found.append(f"n_frames is {n_frames}, expected {frames}")
        for index in range(n_frames):
            image.seek(index)
            image.load()
            duration = image.info.get("duration")
            if duration != delay_ms:
                found.append(f"frame {index} duration is {duration} ms, expected {delay_ms}")
    return found


def main(argv):
    expected = parse_args(argv)
    if expected is None:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    found = check(*expected)
    for message in found:
        print(message)
    if found:
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
