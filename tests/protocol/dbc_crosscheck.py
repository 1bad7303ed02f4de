#!/usr/bin/python3
"""Cross-check of docs/can/flexjoint.dbc against the C++ encoders, by independent readers.

Runs the C++ dump tool (frames produced by the C++ encoders, plus the values they were made
from), reads the candump log with python-can, decodes each frame with the DBC through canmatrix,
and asserts: every frame's id names the expected DBC message, its DLC equals the message size,
every DBC signal of it decodes to the expected physical value (floats compared exactly: the
tool prints them with %.17g), and every message of the DBC was exercised.

Exit 0: all agree. Exit 1: a mismatch. Exit 77 (ctest SKIP_RETURN_CODE): canmatrix or python-can
is not importable; the reason is printed with SKIPPED. Under CI=true, where toolchain/setup.sh has
installed python3-can and python3-canmatrix, that is a failure (exit 1) instead.
"""
import argparse
import json
import os
import subprocess
import sys

SKIP = 77


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dump-tool", required=True)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--workdir", required=True)
    args = ap.parse_args()

    os.makedirs(args.workdir, exist_ok=True)
    # The C++ side first: its own decode self-check runs even when the Python readers are absent.
    subprocess.run([args.dump_tool, args.workdir], check=True)

    try:
        import canmatrix  # noqa: F401
        import canmatrix.formats
        import can
    except ImportError as e:  # pragma: no cover - depends on the machine
        why = (f"cannot import the DBC reader ({e}); install python3-canmatrix and "
               f"python3-can (toolchain/setup.sh) and use {sys.executable}")
        if os.environ.get("CI") == "true":
            print(f"FAIL (CI=true: nothing may be missing): {why}")
            return 1
        print(f"SKIPPED: {why}")
        return SKIP

    db = canmatrix.formats.loadp_flat(args.dbc)
    if getattr(db, "load_errors", None):
        print(f"FAIL: canmatrix reported load errors: {db.load_errors}")
        return 1
    if not db.frames:
        print("FAIL: canmatrix read no messages from the DBC")
        return 1

    with open(os.path.join(args.workdir, "expected.jsonl")) as fh:
        expected = [json.loads(line) for line in fh if line.strip()]
    frames = list(can.LogReader(os.path.join(args.workdir, "frames.log")))
    if len(frames) != len(expected) or not frames:
        print(f"FAIL: {len(frames)} frames in the log, {len(expected)} expectations")
        return 1

    errors = []
    seen = set()
    for i, (msg, exp) in enumerate(zip(frames, expected)):
        where = f"frame {i} id 0x{msg.arbitration_id:03X}"
        if msg.is_extended_id or msg.is_remote_frame:
            errors.append(f"{where}: python-can read it as extended/remote")
            continue
        if msg.arbitration_id != exp["id"] or msg.dlc != exp["dlc"]:
            errors.append(f"{where}: log says id/dlc {msg.arbitration_id}/{msg.dlc}, "
                          f"tool says {exp['id']}/{exp['dlc']}")
        frame = db.frame_by_id(canmatrix.ArbitrationId(msg.arbitration_id))
        if frame is None:
            errors.append(f"{where}: no DBC message with this id")
            continue
        seen.add(frame.name)
        if frame.name != exp["message"]:
            errors.append(f"{where}: DBC names it {frame.name}, C++ encoded {exp['message']}")
        if frame.size != msg.dlc:
            errors.append(f"{where}: DBC size {frame.size} != DLC {msg.dlc}")
        decoded = frame.decode(bytes(msg.data))
        want = exp["signals"]
        if set(decoded) != set(want):
            errors.append(f"{where}: DBC signals {sorted(decoded)} != C++ fields {sorted(want)}")
        for name, value in want.items():
            if name not in decoded:
                continue
            got = float(decoded[name].phys_value)
            if got != float(value):
                errors.append(f"{where} {frame.name}.{name}: DBC {got!r} != C++ {value!r}")

    missing = sorted(f.name for f in db.frames if f.name not in seen)
    if missing:
        errors.append(f"DBC messages never produced by the C++ encoders: {missing}")

    n_signals = sum(len(e["signals"]) for e in expected)
    if errors:
        print(f"FAIL: {len(errors)} mismatches")
        for e in errors:
            print("  " + e)
        return 1
    print(f"OK: {len(frames)} frames, {n_signals} signal values, {len(seen)}/{len(db.frames)} "
          f"DBC messages agree between the C++ encoders and {args.dbc} "
          f"(canmatrix, python-can {can.__version__})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
