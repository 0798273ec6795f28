#!/usr/bin/env python3
"""OpenEXR oracle: prints the time, camera and view attributes of a file written by lensing,
read with the reference OpenEXR library (PyPI `OpenEXR` 3.x bindings), one per line as
`name value value ...` for the Rust test to check:

    fps NUMERATOR DENOMINATOR
    timecode HOURS MINUTES SECONDS FRAME DROP_FRAME
    frame N                      (lensing/frame)
    position X Y Z               (lensing/cameraPosition)
    fov DEGREES                  (lensing/fov)
    world_to_camera 16 floats    (row by row)
    world_to_ndc 16 floats
    views NAME ...               (multiView; absent for a single view)
    channels NAME ...            (sorted)

An attribute the file lacks is left out. Usage: exr_header.py FILE.exr
"""

import sys

import OpenEXR


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    exr = OpenEXR.File(sys.argv[1], separate_channels=True)
    header = exr.header()
    channels = sorted(exr.channels().keys())
    lines = []
    if "framesPerSecond" in header:
        fps = header["framesPerSecond"]
        lines.append(f"fps {fps.numerator} {fps.denominator}")
    if "timeCode" in header:
        t = header["timeCode"]
        lines.append(f"timecode {t.hours} {t.minutes} {t.seconds} {t.frame} {int(t.dropFrame)}")
    if "lensing/frame" in header:
        lines.append(f"frame {header['lensing/frame']}")
    if "lensing/cameraPosition" in header:
        lines.append("position " + " ".join(repr(float(v)) for v in header["lensing/cameraPosition"]))
    if "lensing/fov" in header:
        lines.append(f"fov {float(header['lensing/fov'])!r}")
    for key, name in [("worldToCamera", "world_to_camera"), ("worldToNDC", "world_to_ndc")]:
        if key in header:
            values = [float(v) for row in header[key] for v in row]
            lines.append(name + " " + " ".join(repr(v) for v in values))
    if "multiView" in header:
        lines.append("views " + " ".join(header["multiView"]))
    lines.append("channels " + " ".join(channels))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
