#!/usr/bin/env python3
"""How a motion-blurred frame compares with a reference blur, read with Pillow.

Usage: blur_steps.py FRAME.png REFERENCE.png UNBLURRED.png

All three are 8-bit RGB PNGs of one frame: FRAME with the motion blur under test,
REFERENCE with many more time samples, UNBLURRED without motion blur. The pixels the
shutter changes are those where REFERENCE differs from UNBLURRED by more than 8 levels in
some channel. Over them:

- flat: the share of them on flat steps. A pixel is on a flat step when it is one of a run
  of 3 pixels in a row or a column, all changed by the shutter, over which FRAME stays
  within 1 level in every channel while REFERENCE changes by 6 levels or more in some
  channel (the copies of an edge that a blur of too few shared times leaves);
- changed_mean: the mean absolute difference of FRAME from REFERENCE, in levels, over all
  channels of those pixels;

and over the whole frame, frame_mean, the same mean over every pixel.

Prints "changed=N flat=F changed_mean=M frame_mean=W" and exits 0 (2 for a usage error).
"""

import sys

from PIL import Image

RUN = 3
CHANGED_BY = 8
FLAT_WITHIN = 1
REFERENCE_CHANGES_BY = 6


def pixels(path):
    image = Image.open(path).convert("RGB")
    return image.size, list(image.getdata())


def spread(values):
    """The largest change of any channel over `values` (RGB triples)."""
    return max(max(v[c] for v in values) - min(v[c] for v in values) for c in range(3))


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    (size, frame), (ref_size, reference), (still_size, still) = (
        pixels(p) for p in argv[1:4]
    )
    if not size == ref_size == still_size:
        print(f"sizes differ: {size} {ref_size} {still_size}", file=sys.stderr)
        return 2
    width, height = size
    changed = [
        max(abs(a - b) for a, b in zip(r, s)) > CHANGED_BY
        for r, s in zip(reference, still)
    ]
    flat = [False] * len(frame)
    for step in (1, width):
        for y in range(height):
            for x in range(width):
                last = (x + RUN - 1, y) if step == 1 else (x, y + RUN - 1)
                if last[0] >= width or last[1] >= height:
                    continue
                run = [y * width + x + k * step for k in range(RUN)]
                if not all(changed[i] for i in run):
                    continue
                if spread([frame[i] for i in run]) <= FLAT_WITHIN and spread(
                    [reference[i] for i in run]
                ) >= REFERENCE_CHANGES_BY:
                    for i in run:
                        flat[i] = True
    errors = [sum(abs(a - b) for a, b in zip(f, r)) for f, r in zip(frame, reference)]
    count = sum(changed)
    on_steps = sum(1 for c, f in zip(changed, flat) if c and f)
    changed_error = sum(e for c, e in zip(changed, errors) if c)
    print(
        f"changed={count} flat={on_steps / max(count, 1):.4f} "
        f"changed_mean={changed_error / max(3 * count, 1):.3f} "
        f"frame_mean={sum(errors) / (3 * len(errors)):.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
