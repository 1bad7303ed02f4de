#!/usr/bin/env python3
"""Turns a `candump -L` log into seed inputs of the firmware-loop fuzz target
(tests/protocol/fuzz_firmware_loop.cpp, whose header comment defines the input: two header bytes,
then ops).

Lines: "(SECONDS.MICROS) IFACE ID#DATA" (classic; ID of 3 hex digits standard, 8 extended, the
error flag 0x20000000 as SocketCAN sets it; DATA "R" or "R<dlc>" for a remote frame; a "_<dlc>"
suffix for a raw DLC above 8) and "(SECONDS.MICROS) IFACE ID##<flags><DATA>" (CAN FD: flags 1 is
BRS). Every frame becomes a frame op (0x7_ for a standard data frame, FD and BRS in its arg; 0x6_
with the raw flags for anything else) on the bus of its joint, as the header routes the joints.

Ticks: a lockstep log of fj-hil (docs/hil.md; host_sim/include/fj/sim/hil/lockstep.hpp) carries
the plant's SYNC (id 0x080, DLC 1) before each firmware tick and the controller's REPORT (0x7F0)
after it. Then the frames after REPORT(k-1) and before SYNC(k) are tick k's input and become its
frame ops, SYNC(k) becomes a tick op, and the frames between SYNC(k) and REPORT(k), which the
firmware sent, are left out (--keep-sent keeps them). Any other log is cut into ticks by its
timestamps (--period-s), and a gap of several periods becomes one tick op that jumps by it.
The capture script's marker frames (0x7FE, 0x7FD) are left out.

Output: one file per window of --window ticks (the first at the log's first tick, the others
evenly spread over the log, --windows in all), each at most --max-bytes long (cut at an op).

  candump_to_corpus.py LOG OUTDIR [--protocol cansimple|cia402] [--streamed] [--law 0..3]
                       [--buses 2..4] [--bus-of-joint A,B] [--window N] [--windows K]
                       [--max-bytes N] [--period-s S] [--keep-sent] [--name PREFIX]
Exit 0 and the files written, one per line; 1 on a malformed line or a log without frames.
"""
import argparse
import os
import re
import sys

LINE = re.compile(r"^\((\d+)\.(\d{6})\)\s+(\S+)\s+([0-9A-Fa-f]+)(##?)(\S*)\s*$")
SYNC_ID, REPORT_ID = 0x080, 0x7F0
MARKERS = (0x7FE, 0x7FD)
FLAG_EFF, FLAG_RTR, FLAG_ERR, FLAG_FD, FLAG_BRS = 0x01, 0x02, 0x04, 0x08, 0x10
WAYPOINT_NODE = 0x36  # fj/protocol/waypoint_frame.hpp kDefaultNodeId
LINK_FIRST_NODE = 0x20


class Frame:
    def __init__(self, t_us, fid, flags, dlc, data):
        self.t_us, self.id, self.flags, self.dlc, self.data = t_us, fid, flags, dlc, data


def parse_line(line):
    m = LINE.match(line)
    if not m:
        raise ValueError("not a candump -L frame line")
    t_us = int(m.group(1)) * 1_000_000 + int(m.group(2))
    ident, sep, rest = m.group(4), m.group(5), m.group(6)
    if len(ident) not in (3, 8):
        raise ValueError("bad id")
    fid = int(ident, 16)
    flags = 0
    if len(ident) == 8:
        if fid & 0x20000000:
            flags |= FLAG_ERR
            fid &= 0x1FFFFFFF
        else:
            flags |= FLAG_EFF
    if sep == "##":
        if not rest:
            raise ValueError("CAN FD frame without its flags digit")
        fd_flags = int(rest[0], 16)
        flags |= FLAG_FD | (FLAG_BRS if fd_flags & 1 else 0)
        payload = rest[1:]
        if len(payload) % 2 or len(payload) > 128:
            raise ValueError("bad CAN FD data")
        data = bytes.fromhex(payload)
        return Frame(t_us, fid, flags, len(data), data)
    if rest[:1] in ("R", "r"):
        dlc = int(rest[1:], 16) if len(rest) > 1 else 0
        if dlc > 15:
            raise ValueError("bad RTR length")
        return Frame(t_us, fid, flags | FLAG_RTR, dlc, bytes(min(dlc, 8)))
    payload, _, raw_dlc = rest.partition("_")
    if len(payload) % 2 or len(payload) > 16:
        raise ValueError("bad data length")
    data = bytes.fromhex(payload)
    dlc = int(raw_dlc, 16) if raw_dlc else len(data)
    if dlc > 15:
        raise ValueError("bad raw DLC")
    return Frame(t_us, fid, flags, dlc, data)


def read_log(path):
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                frames.append(parse_line(line))
            except ValueError as e:
                raise SystemExit(f"{path}:{n}: {e}: {line.rstrip()!r}")
    return frames


def is_lockstep(frames):
    return any(f.id == REPORT_ID and not f.flags for f in frames) and any(
        f.id == SYNC_ID and f.dlc == 1 and not f.flags for f in frames)


def ticks_of(frames, period_us, keep_sent):
    """A list of ticks, each (delta, [frames before it]); delta is the tick's distance from the
    previous one in periods (1 in lockstep)."""
    ticks, pending = [], []
    frames = [f for f in frames if not (f.id in MARKERS and not f.flags)]
    if is_lockstep(frames):
        sent = False
        for f in frames:
            std = not (f.flags & (FLAG_EFF | FLAG_ERR))
            if std and f.id == SYNC_ID and f.dlc == 1 and not sent:
                ticks.append((1, pending))
                pending, sent = [], True
            elif std and f.id == REPORT_ID:
                sent = False
            elif not sent or keep_sent:
                pending.append(f)
        return ticks
    t0 = frames[0].t_us
    current = 0
    for f in frames:
        k = (f.t_us - t0) // period_us
        if k > current:
            ticks.append((k - current if ticks else 1, pending))
            pending, current = [], k
        pending.append(f)
    ticks.append((1, pending))
    return ticks


def joint_of(fid, protocol):
    """The joint (0, 1) a standard id belongs to, 'planner' for the waypoint stream, or None."""
    node, cmd = fid >> 5, fid & 0x1F
    if node == WAYPOINT_NODE:
        return "planner"
    if node in (LINK_FIRST_NODE, LINK_FIRST_NODE + 1) and cmd == 0x01:
        return node - LINK_FIRST_NODE
    if protocol == "cansimple":
        return node if node in (0, 1) else None
    co_node, function = fid & 0x7F, fid & 0x780
    if function in (0x080, 0x180, 0x200, 0x280, 0x580, 0x600, 0x700) and co_node in (1, 2):
        return co_node - 1
    return None


def frame_op(f, bus):
    """The op bytes of one frame on `bus`."""
    length = min(f.dlc, 64)
    payload = (f.data + bytes(64))[:length]
    if not f.flags & ~(FLAG_FD | FLAG_BRS) and f.id <= 0x7FF:
        arg = bus | (4 if f.flags & FLAG_FD else 0) | (8 if f.flags & FLAG_BRS else 0)
        return bytes([0x70 | arg]) + f.id.to_bytes(2, "little") + bytes([f.dlc]) + payload
    wide = f.id > 0xFFFF
    head = bytes([0x60 | bus | (4 if wide else 0), f.flags])
    return head + f.id.to_bytes(4 if wide else 2, "little") + bytes([f.dlc]) + payload


def tick_op(delta):
    """tick(last + delta): 0x00 for the next period, 0x1_ up to 4095 periods, else 0x30 (u32)."""
    if delta == 1:
        return b"\x00"
    if delta < 4096:
        return bytes([0x10 | (delta >> 8), delta & 0xFF])
    return bytes([0x30]) + min(delta, 0xFFFFFFFF).to_bytes(4, "little")


def header(a):
    h0 = (1 if a.protocol == "cia402" else 0) | (a.law << 1) | (8 if a.streamed else 0) | \
        ({2: 0, 3: 1, 4: 2}[a.buses] << 4)
    b0, b1 = a.bus_of_joint
    return bytes([h0, (b0 & 3) | ((b1 & 3) << 2)])


def encode_window(ticks, a):
    out = bytearray(header(a))
    for delta, frames in ticks:
        ops = bytearray()
        for f in frames:
            j = joint_of(f.id, a.protocol) if not f.flags & (FLAG_EFF | FLAG_ERR) else None
            bus = a.buses - 1 if j == "planner" else (a.bus_of_joint[j] if j is not None else 0)
            ops += frame_op(f, bus % a.buses)
        ops += tick_op(delta)
        if len(out) + len(ops) > a.max_bytes:
            break
        out += ops
    return bytes(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("outdir")
    ap.add_argument("--protocol", choices=("cansimple", "cia402"), default="cansimple")
    ap.add_argument("--streamed", action="store_true")
    ap.add_argument("--law", type=int, choices=range(4), default=0)
    ap.add_argument("--buses", type=int, choices=(2, 3, 4), default=2)
    ap.add_argument("--bus-of-joint", default="0,1")
    ap.add_argument("--window", type=int, default=40, help="ticks per file")
    ap.add_argument("--windows", type=int, default=4, help="files")
    ap.add_argument("--max-bytes", type=int, default=1024)
    ap.add_argument("--period-s", type=float, default=0.001)
    ap.add_argument("--keep-sent", action="store_true")
    ap.add_argument("--name", default=None)
    a = ap.parse_args()
    a.bus_of_joint = [int(x) % a.buses for x in a.bus_of_joint.split(",")]
    if len(a.bus_of_joint) != 2:
        raise SystemExit("--bus-of-joint: two buses, one per joint")
    frames = read_log(a.log)
    if not frames:
        print(f"{a.log}: no frames", file=sys.stderr)
        return 1
    ticks = ticks_of(frames, max(1, round(a.period_s * 1e6)), a.keep_sent)
    if not ticks:
        print(f"{a.log}: no ticks", file=sys.stderr)
        return 1
    os.makedirs(a.outdir, exist_ok=True)
    name = a.name or os.path.splitext(os.path.basename(a.log))[0]
    last_start = max(0, len(ticks) - a.window)
    starts = sorted({round(i * last_start / max(1, a.windows - 1)) for i in range(a.windows)})
    for i, s in enumerate(starts):
        path = os.path.join(a.outdir, f"{name}-w{i:02d}")
        with open(path, "wb") as f:
            f.write(encode_window(ticks[s:s + a.window], a))
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
