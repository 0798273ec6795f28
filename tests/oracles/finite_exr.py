#!/usr/bin/env python3
"""OpenEXR oracle: checks that no sample of FILE is infinite or NaN, reading it with the
reference OpenEXR library (PyPI `OpenEXR` 3.x bindings) rather than our own code.

Usage: finite_exr.py FILE.exr
Prints one line per channel, "NAME TYPE MIN MAX" (TYPE "half", "float" or "uint"), in name
order, then "ok" and exits 0; or, where a channel holds non-finite samples, prints
"NAME: N non-finite samples" for each and exits 1 (2 for a usage error).
"""

import sys

import numpy as np
import OpenEXR


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    exr = OpenEXR.File(sys.argv[1], separate_channels=True)
    problems = []
    for name, channel in sorted(exr.channels().items()):
        values = np.asarray(channel.pixels)
        kind = {np.float16: "half", np.float32: "float", np.uint32: "uint"}.get(
            values.dtype.type, str(values.dtype)
        )
        bad = int(np.count_nonzero(~np.isfinite(values.astype(np.float64))))
        if bad:
            problems.append(f"{name}: {bad} non-finite samples")
        print(f"{name} {kind} {float(values.min())!r} {float(values.max())!r}")
    for problem in problems:
        print(problem)
    if problems:
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
