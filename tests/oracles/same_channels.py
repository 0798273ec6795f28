#!/usr/bin/env python3
"""OpenEXR oracle: checks that every channel NAME of FILE_B is, value for value, channel
PREFIX + NAME of FILE_A, read with the reference OpenEXR library (PyPI `OpenEXR` 3.x
bindings). Used to check that a multi-view file holds the same eyes as separate files.
PREFIX may be empty (`""`) for the default view.

Usage: same_channels.py FILE_A PREFIX FILE_B
Prints "ok" and exits 0, or prints each difference and exits 1 (2 for a usage error).
"""

import sys

import numpy as np
import OpenEXR


def channels(path):
    exr = OpenEXR.File(path, separate_channels=True)
    return {name: np.array(channel.pixels) for name, channel in exr.channels().items()}


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        sys.exit(2)
    a, prefix, b = channels(sys.argv[1]), sys.argv[2], channels(sys.argv[3])
    problems = []
    for name, values in sorted(b.items()):
        other = a.get(prefix + name)
        if other is None:
            problems.append(f"{sys.argv[1]} has no channel {prefix + name}")
        elif other.shape != values.shape or not np.array_equal(other, values, equal_nan=True):
            problems.append(f"{prefix + name} differs from {name} of {sys.argv[3]}")
    if not b:
        problems.append(f"{sys.argv[3]} has no channels")
    if problems:
        print("\n".join(problems))
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
