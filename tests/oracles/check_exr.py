#!/usr/bin/env python3
"""OpenEXR oracle: checks a file written by lensing against expected values, reading it with
the reference OpenEXR library (PyPI `OpenEXR` 3.x bindings) rather than our own code.

Usage: check_exr.py FILE.exr EXPECTED.json

EXPECTED.json:
    {"width": W, "height": H,
     "channels": {"NAME": {"type": "half" | "float", "values": [W*H floats, row-major]}},
     "chromaticities": [rx, ry, gx, gy, bx, by, wx, wy]}

The values must already be rounded to the file's precision: every comparison is exact (in
float32, NaN equal to NaN). Checks the channel set, each channel's pixel type, the data
window size, every value and the chromaticities attribute. Prints "ok" and exits 0, or
prints each difference and exits 1 (2 for a usage error).
"""

import json
import sys

import numpy as np
import OpenEXR

PIXEL_TYPES = {
    OpenEXR.HALF: "half",
    OpenEXR.FLOAT: "float",
    OpenEXR.UINT: "uint",
}

# How many differing samples of one channel to list before summarising.
MAX_LISTED = 5


def data_window_size(header):
    """(width, height) of the header's data window."""
    low, high = header["dataWindow"]
    return int(high[0] - low[0] + 1), int(high[1] - low[1] + 1)


def check_size(header, expected):
    """Differences between the data window and the expected size."""
    got = data_window_size(header)
    want = (expected["width"], expected["height"])
    return [] if got == want else [f"data window is {got[0]}x{got[1]}, expected {want[0]}x{want[1]}"]


def check_channel_set(channels, expected):
    """Differences between the file's channel names and the expected ones."""
    got, want = set(channels), set(expected["channels"])
    problems = []
    if want - got:
        problems.append(f"missing channels: {sorted(want - got)}")
    if got - want:
        problems.append(f"unexpected channels: {sorted(got - want)}")
    return problems


def differing_samples(name, got, want, width):
    """Descriptions of the samples where `got` and `want` (flat float32 arrays) differ."""
    bad = np.flatnonzero(~((got == want) | (np.isnan(got) & np.isnan(want))))
    problems = [
        f"{name}[x={i % width}, y={i // width}] is {got[i]}, expected {want[i]}"
        for i in bad[:MAX_LISTED]
    ]
    if len(bad) > MAX_LISTED:
        problems.append(f"{name}: {len(bad)} of {len(want)} samples differ")
    return problems


def check_channel(name, channel, spec, width):
    """Differences between one channel of the file and its expected type and values."""
    problems = []
    pixel_type = PIXEL_TYPES.get(channel.type(), str(channel.type()))
    if pixel_type != spec["type"]:
        problems.append(f"{name} is {pixel_type}, expected {spec['type']}")
    got = np.asarray(channel.pixels).astype(np.float32).ravel()
    want = np.asarray(spec["values"], dtype=np.float64).astype(np.float32)
    if got.shape != want.shape:
        return problems + [f"{name} has {got.size} samples, expected {want.size}"]
    return problems + differing_samples(name, got, want, width)


def check_chromaticities(header, expected):
    """Differences between the chromaticities attribute and the expected primaries."""
    if "chromaticities" not in header:
        return ["no chromaticities attribute"]
    got = np.asarray(header["chromaticities"], dtype=np.float64).astype(np.float32)
    want = np.asarray(expected["chromaticities"], dtype=np.float64).astype(np.float32)
    if got.shape != want.shape or not np.array_equal(got, want):
        return [f"chromaticities are {got.tolist()}, expected {want.tolist()}"]
    return []


def check(path, expected):
    """Every difference between the file at `path` and `expected`."""
    try:
        exr = OpenEXR.File(path, separate_channels=True)
    except Exception as error:  # the bindings raise several kinds
        return [f"cannot read {path}: {error}"]
    if len(exr.parts) != 1:
        return [f"{len(exr.parts)} parts, expected 1"]
    header, channels = exr.header(), exr.channels()
    problems = check_size(header, expected) + check_channel_set(channels, expected)
    for name, spec in sorted(expected["channels"].items()):
        if name in channels:
            problems += check_channel(name, channels[name], spec, expected["width"])
    return problems + check_chromaticities(header, expected)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(argv[2], encoding="utf-8") as file:
        expected = json.load(file)
    problems = check(argv[1], expected)
    for problem in problems:
        print(problem)
    if not problems:
        print("ok")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
