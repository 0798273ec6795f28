#!/usr/bin/env python3
"""The instruction-count guard (issue 22): a speed check that does not drift.

Wall time on a shared machine drifts by about 15%; the instruction count of a render under
valgrind's callgrind, on one thread, repeats within 0.002% on one machine. This script
renders the standard renders below with the release binary under callgrind, one thread
each, in a scratch folder, and compares each whole-process instruction count (Ir) with the
record, benches/instructions.json.

    tools/instruction_counts.py            measure and compare with the record (CI)
    tools/instruction_counts.py --record   measure and write the record

The rule:
  * A count more than 3% above the record fails, and so does one more than 3% below it: a
    change that big updates the record in the same commit. A commit that changes the record
    must also change docs/PERFORMANCE.md, saying what the instructions bought.
  * The record holds the rustc version and the CPU model it was made with (glibc picks
    AVX2 or AVX-512 variants, which move the counts by a few per cent). When either differs
    here, the recorded commit (the last commit that changed the record) is checked out into
    a temporary git worktree, built there and measured in the same run, and the counts are
    compared with its counts instead, by the same 3% rule. That needs the git history.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECORD = "benches/instructions.json"
LIMIT = 3.0  # per cent, either way

# Name, arguments of `lensing` (run from a scratch folder, the scene from the repository)
# and the files the render must write there. The sizes make the per-pixel work most of
# each count (start-up alone is 0.3 to 1.5 G instructions); each takes under a minute.
RENDERS = [
    ("still", ["benches/scenes/default.ron", "--resolution", "960x540", "--samples", "1"],
     ["output/default.png"]),
    ("motion blur", ["benches/scenes/flyby.ron", "--frames", "30", "--resolution", "480x270",
                     "--samples", "1"],
     ["output/flyby.frames-30-31.gif", "output/flyby/flyby.0031.png"]),
    ("adaptive", ["benches/scenes/default.ron", "--resolution", "640x360"],
     ["output/default.png"]),
    ("gif frame", ["benches/scenes/orbit.ron", "--frames", "0", "--resolution", "640x360",
                   "--samples", "1"],
     ["output/orbit.frames-0-1.gif"]),
]


def fail(message):
    sys.exit(f"instruction counts: FAIL: {message}")


def run(args, cwd=ROOT, env=None):
    done = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        fail(f"`{' '.join(map(str, args))}` exited with {done.returncode}:\n"
             f"{done.stdout}{done.stderr}")
    return done.stdout.strip()


def command(args):
    return " ".join(["lensing", "--quiet", "render", *args, "--threads", "1"])


def machine():
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                if line.startswith("model name")), "unknown")
    return {"rustc": run(["rustc", "--version"]), "cpu": cpu}


def measure(binary, root, label):
    """The instruction count of each render, by name, with `binary` and `root`'s scenes."""
    counts = {}
    for name, args, outputs in RENDERS:
        print(f"{label}: {name}: {command(args)}", end="", flush=True)
        start = time.monotonic()
        with tempfile.TemporaryDirectory(prefix="lensing-instructions-") as scratch:
            scratch = Path(scratch)
            out, log = scratch / "callgrind.out", scratch / "valgrind.log"
            argv = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    f"--log-file={log}", str(binary), "--quiet", "render",
                    str(root / args[0]), *args[1:], "--threads", "1"]
            done = subprocess.run(argv, cwd=scratch, capture_output=True, text=True)
            if done.returncode != 0:
                fail(f"render {name!r} exited with {done.returncode}:\n{done.stdout}"
                     f"{done.stderr}{log.read_text() if log.exists() else ''}")
            for output in outputs:
                path = scratch / output
                if not path.is_file() or path.stat().st_size == 0:
                    fail(f"render {name!r} did not write {output}")
            totals = [line.split()[1] for line in out.read_text().splitlines()
                      if line.startswith("summary:")]
            if len(totals) != 1:
                fail(f"no total in callgrind's output of render {name!r}")
            counts[name] = int(totals[0])
        print(f" ({time.monotonic() - start:.0f} s)")
    return counts


def recorded_commit():
    """The last commit that changed the record."""
    if run(["git", "rev-parse", "--is-shallow-repository"]) == "true":
        fail("this is a shallow clone: the recorded commit cannot be found and built "
             "(git fetch --unshallow)")
    commit = run(["git", "log", "-1", "--format=%H", "--", RECORD])
    if not commit:
        fail(f"{RECORD} is in no commit")
    return commit


def measure_recorded_commit(commit, scratch):
    """The counts of `commit`, built and measured in a worktree under `scratch`."""
    tree = scratch / "recorded"
    run(["git", "worktree", "add", "--quiet", "--detach", str(tree), commit])
    try:
        print(f"building the recorded commit {commit[:12]} in release mode in a "
              "temporary worktree (a few minutes) ...", flush=True)
        env = dict(os.environ, CARGO_TARGET_DIR=str(scratch / "target"))
        run(["cargo", "build", "--release", "--quiet"], cwd=tree, env=env)
        binary = scratch / "target" / "release" / "lensing"
        return measure(binary, tree, f"measuring {commit[:12]}")
    finally:
        run(["git", "worktree", "remove", "--force", str(tree)])


def checked_record():
    """The record, once HEAD keeps the rule and the record has this script's commands."""
    changed = run(["git", "diff-tree", "-r", "--root", "-m", "--first-parent",
                   "--name-only", "--no-commit-id", "HEAD"]).splitlines()
    if RECORD in changed and "docs/PERFORMANCE.md" not in changed:
        fail(f"HEAD changes {RECORD} but not docs/PERFORMANCE.md: say there what the "
             "instructions bought")
    record = json.loads((ROOT / RECORD).read_text())
    for entry in record["renders"]:
        args = next((a for n, a, _ in RENDERS if n == entry["name"]), None)
        if args is None or entry["command"] != command(args):
            fail(f"the render {entry['name']!r} is not recorded with this script's command "
                 f"(record: {entry['command']}): re-record with --record")
    return record


def table(counts, reference, label):
    print(f"\n{'render':<12} {'instructions':>16} {label:>16} {'change':>8}")
    bad = []
    for name, _, _ in RENDERS:
        now, then = counts[name], reference.get(name)
        if then is None:
            print(f"{name:<12} {now:>16,} {'-':>16}")
            bad.append(f"{name}: {now:,} instructions, none in the {label}")
            continue
        change = 100.0 * (now - then) / then
        verdict = "FAIL" if abs(change) > LIMIT else "ok"
        print(f"{name:<12} {now:>16,} {then:>16,} {change:>+7.3f}%  {verdict}")
        if verdict == "FAIL":
            bad.append(f"{name}: {now:,} instructions, {label} {then:,}, {change:+.3f}%")
    return bad


def main():
    record_mode = sys.argv[1:] == ["--record"]
    if sys.argv[1:] and not record_mode:
        sys.exit(__doc__)
    if not shutil.which("valgrind"):
        fail("valgrind is not installed (apt-get install valgrind)")
    here = machine()
    if not record_mode:
        record = checked_record()
        same = (record["rustc"], record["cpu"]) == (here["rustc"], here["cpu"])
        commit = None if same else recorded_commit()
        if not same:
            print(f"the record was made with {record['rustc']} on {record['cpu']}; this is "
                  f"{here['rustc']} on {here['cpu']}: comparing with the recorded commit "
                  f"{commit[:12]}, measured here after this one")
    run(["cargo", "build", "--release", "--quiet"])
    counts = measure(ROOT / "target" / "release" / "lensing", ROOT, "measuring")

    if record_mode:
        record = {**here, "renders": [{"name": name, "command": command(args),
                                       "instructions": counts[name]}
                                      for name, args, _ in RENDERS]}
        (ROOT / RECORD).write_text(json.dumps(record, indent=2) + "\n")
        print(f"\n{'render':<12} {'instructions':>16}")
        for name, _, _ in RENDERS:
            print(f"{name:<12} {counts[name]:>16,}")
        print(f"\nwrote {RECORD} ({here['rustc']}, {here['cpu']}); commit it together "
              "with what docs/PERFORMANCE.md says the instructions bought")
        return

    if same:
        bad = table(counts, {e["name"]: e["instructions"] for e in record["renders"]},
                    "record")
    else:
        with tempfile.TemporaryDirectory(prefix="lensing-recorded-") as scratch:
            reference = measure_recorded_commit(commit, Path(scratch))
        bad = table(counts, reference, commit[:12])

    if bad:
        fail(f"instruction counts changed by more than {LIMIT:g}%:\n  " + "\n  ".join(bad)
             + "\nIf that is intended, re-record (tools/instruction_counts.py --record) and "
             "say in docs/PERFORMANCE.md what the instructions bought, in the same commit.")
    print(f"\ninstruction counts: ok (within {LIMIT:g}%)")


if __name__ == "__main__":
    main()
