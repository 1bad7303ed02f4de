#!/usr/bin/python3
"""Decode a candump log (candump -L format) with the project's DBC and print the signals.

    tools/decode_candump.py [--dbc docs/can/flexjoint.dbc ...] [--json] [--strict] LOG [LOG ...]
    candump -L vcan0 | tools/decode_candump.py -

--dbc may be given more than once (a bus with CiA 402 drives and link encoders: cia402.dbc and
flexjoint.dbc); a frame is decoded by the first DBC that has its id.
One line per frame: time, interface, id, message name and every signal with its physical value
and unit (enumerated values also by name). Frames the DBC cannot decode are listed with the
reason: unknown id, DLC different from the message size, remote or error frame. --json prints
one JSON object per frame instead (keys: t, channel, id, extended, dlc, data, message, signals,
labels, problem). --strict: exit 1 when any frame had a problem.

Needs Debian's python3-can and python3-canmatrix (run with /usr/bin/python3); exits 77 with a
message when they are missing.
"""
import argparse
import json
import logging
import os
import sys

SKIP = 77
DEFAULT_DBC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "can",
                           "flexjoint.dbc")


def load_dbc(path):
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(path)
    if not db.frames:
        raise ValueError(f"no messages in {path}")
    return db


def decode_message(db, msg):
    """One python-can Message -> dict (see the module doc for the keys)."""
    import canmatrix
    out = {"t": msg.timestamp, "channel": msg.channel, "id": msg.arbitration_id,
           "extended": bool(msg.is_extended_id), "dlc": msg.dlc, "data": bytes(msg.data).hex(),
           "message": None, "signals": {}, "labels": {}, "problem": None}
    if msg.is_error_frame:
        out["problem"] = "error frame"
        return out
    frame = None
    for one in db if isinstance(db, list) else [db]:
        frame = one.frame_by_id(canmatrix.ArbitrationId(msg.arbitration_id,
                                                        extended=bool(msg.is_extended_id)))
        if frame is not None:
            break
    if frame is None:
        out["problem"] = "unknown id"
        return out
    out["message"] = frame.name
    if msg.is_remote_frame:
        out["problem"] = "remote frame"
    elif msg.dlc != frame.size:
        out["problem"] = f"DLC {msg.dlc}, the DBC says {frame.size}"
    else:
        for name, sig in frame.decode(bytes(msg.data)).items():
            value = sig.phys_value
            out["signals"][name] = float(value) if sig.signal.is_float else int(value) \
                if float(value).is_integer() else float(value)
            if isinstance(sig.named_value, str):
                out["labels"][name] = sig.named_value
    return out


def read_log(source):
    import can
    reader = can.io.CanutilsLogReader(source)
    return list(reader)


def format_text(d, db_units):
    head = f"({d['t']:.6f}) {d['channel']} " + (f"{d['id']:08X}" if d["extended"] else f"{d['id']:03X}")
    name = d["message"] or "?"
    if d["problem"]:
        return f"{head} {name}: {d['problem']} (data {d['data'] or '-'}; not decoded)"
    parts = []
    for sig, value in d["signals"].items():
        unit = db_units.get((d["message"], sig), "")
        text = f"{sig}={value:g}" if isinstance(value, float) else f"{sig}={value}"
        if sig in d["labels"]:
            text += f" ({d['labels'][sig]})"
        parts.append(text + (f" {unit}" if unit else ""))
    return f"{head} {name} " + " ".join(parts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+", help="candump -L log files, or - for stdin")
    ap.add_argument("--dbc", action="append", help="DBC file (repeatable; default docs/can/flexjoint.dbc)")
    ap.add_argument("--json", action="store_true", help="one JSON object per frame")
    ap.add_argument("--strict", action="store_true", help="exit 1 if any frame had a problem")
    args = ap.parse_args(argv)
    # canmatrix warns on import about optional formats (ldf, xls) it cannot load: not ours.
    logging.getLogger("canmatrix").setLevel(logging.ERROR)
    try:
        import can  # noqa: F401
        import canmatrix  # noqa: F401
    except ImportError as e:
        print(f"SKIPPED: {e}; install python3-can and python3-canmatrix (toolchain/setup.sh) "
              f"and run with /usr/bin/python3", file=sys.stderr)
        return SKIP
    db = [load_dbc(p) for p in (args.dbc or [DEFAULT_DBC])]
    units = {(f.name, s.name): s.unit for one in db for f in one.frames for s in f.signals}
    problems = 0
    for path in args.logs:
        messages = read_log(sys.stdin if path == "-" else path)
        for msg in messages:
            d = decode_message(db, msg)
            problems += d["problem"] is not None
            print(json.dumps(d) if args.json else format_text(d, units))
    return 1 if args.strict and problems else 0


if __name__ == "__main__":
    sys.exit(main())
