#!/usr/bin/python3
"""Where a PIL image's loop tick spends its instructions: a flat profile by function (and by
source line with --lines), from QEMU's own execution log. A developer tool, not a test.

QEMU runs the image with -singlestep (one guest instruction per translation block) and
`-d exec,nochain` (every executed block logged), so each log line is one executed instruction.
A line belongs to the tick from the entry of --root (the SysTick handler) until one of the
root's own return instructions executes; the background (plant, drives, encoders) is skipped.
Ticks --skip .. --skip+--ticks are counted (the first ones are boot, before Run), then QEMU is
stopped. The counts are exact instructions, like run_bench.py's mean but per function.

    tests/pil/profile_tick.py --qemu qemu-system-arm --machine mps2-an386 \\
        --objdump arm-none-eabi-objdump --nm arm-none-eabi-nm \\
        --image build/cortex-m4f/tests/pil/fj-pil-paper-case2 [--skip 1000 --ticks 100] [--lines]
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile

import armtools

TRACE_RE = re.compile(rb"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")


def symbols(nm, image):
    """Sorted (address, size, name) of the image's functions (Thumb bit cleared)."""
    out = subprocess.run([nm, "-S", "-n", "--defined-only", image], check=True,
                         stdout=subprocess.PIPE).stdout.decode("utf-8", "replace")
    syms = []
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[2].lower() in ("t", "w"):
            syms.append((int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]))
    syms.sort()
    return syms


def return_pcs(objdump, image, root):
    """Addresses of the root function's own return instructions (a tail call out of the root
    would end the tick early: none in the images, whose handler returns itself)."""
    text = subprocess.run([objdump, "-d", "--no-show-raw-insn", image], check=True,
                          stdout=subprocess.PIPE).stdout.decode("utf-8", "replace")
    pcs, inside = [], False
    for line in text.splitlines():
        m = armtools.FUNC_RE.match(line)
        if m:
            inside = m.group(2) == root
            continue
        m = armtools.INSN_RE.match(line)
        if inside and m:
            mnem, ops = m.group(2).split(".")[0], m.group(3)
            if (mnem == "bx" and ops.strip() == "lr") or (mnem in ("pop", "ldmia") and "pc" in ops) or \
                    (mnem == "ldr" and ops.startswith("pc,")):
                pcs.append(int(m.group(1), 16))
    if not pcs:
        armtools.fail(f"no return instruction found in {root}")
    return set(pcs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--machine", required=True)
    ap.add_argument("--objdump", required=True)
    ap.add_argument("--nm", required=True)
    ap.add_argument("--addr2line", default="arm-none-eabi-addr2line")
    ap.add_argument("--cxxfilt", default="arm-none-eabi-c++filt")
    ap.add_argument("--image", required=True)
    ap.add_argument("--root", default="SysTick_Handler")
    ap.add_argument("--skip", type=int, default=1000, help="ticks not counted first (boot)")
    ap.add_argument("--ticks", type=int, default=100, help="ticks counted")
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--lines", action="store_true", help="also a profile by source line (needs -g)")
    a = ap.parse_args()
    funcs = armtools.disassemble(a.objdump, a.image)
    rets = return_pcs(a.objdump, a.image, a.root)
    entry = funcs[a.root].address
    syms = symbols(a.nm, a.image)
    starts = [s[0] for s in syms]

    # Log only the code the tick can reach (-dfilter): the background's plant is most of the
    # instructions and would otherwise be logged too.
    reach = set(armtools.reachable(funcs, a.root))
    ranges = [f"{addr:#x}+{max(size, 2):#x}" for addr, size, name in syms
              if name in reach]
    if not ranges:
        armtools.fail(f"no function of the image is reachable from {a.root}")
    fifo_dir = tempfile.mkdtemp()
    fifo = os.path.join(fifo_dir, "exec.log")
    os.mkfifo(fifo)
    cmd = [a.qemu, "-M", a.machine, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off",
           "-singlestep", "-d", "exec,nochain", "-dfilter", ",".join(ranges), "-D", fifo, "-kernel", a.image]
    qemu = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    per_pc = collections.Counter()
    ticks, in_tick = 0, False
    with open(fifo, "rb", buffering=1 << 20) as log:
        for line in log:
            m = TRACE_RE.match(line)
            if not m:
                continue
            pc = int(m.group(1), 16)
            if not in_tick:
                if pc == entry:
                    in_tick = True
                    ticks += 1
                else:
                    continue
            if ticks > a.skip:
                per_pc[pc] += 1
            if pc in rets:
                in_tick = False
                if ticks >= a.skip + a.ticks:
                    break
    qemu.kill()
    qemu.wait()
    os.unlink(fifo)
    os.rmdir(fifo_dir)
    counted = ticks - a.skip
    if counted < a.ticks:
        armtools.fail(f"the image ran {ticks} ticks, fewer than --skip {a.skip} + --ticks {a.ticks}")
    total = sum(per_pc.values())
    by_func = collections.Counter()
    for pc, n in per_pc.items():
        i = bisect.bisect_right(starts, pc) - 1
        name = syms[i][2] if i >= 0 and pc < syms[i][0] + max(syms[i][1], 2) else f"?{pc:#x}"
        by_func[name] += n
    print(f"{a.image}: {total / counted:.0f} instructions per tick (mean over ticks "
          f"{a.skip + 1}..{a.skip + counted}, {a.root} entry to return)")
    top = by_func.most_common(a.top)
    shown = subprocess.run([a.cxxfilt], input="\n".join(n for n, _ in top).encode(), check=True,
                           stdout=subprocess.PIPE).stdout.decode("utf-8", "replace").splitlines()
    print(f"{'instr/tick':>10} {'share':>6}  function")
    for (name, n), pretty in zip(top, shown):
        short = pretty if len(pretty) <= 150 else pretty[:60] + " ... " + pretty[-85:]
        print(f"{n / counted:10.1f} {100 * n / total:5.1f}%  {short}")
    if a.lines:
        pcs = sorted(per_pc)
        out = subprocess.run([a.addr2line, "-e", a.image] + [f"{pc:#x}" for pc in pcs], check=True,
                             stdout=subprocess.PIPE).stdout.decode("utf-8", "replace").splitlines()
        by_line = collections.Counter()
        for pc, where in zip(pcs, out):
            by_line[where.split(" (")[0]] += per_pc[pc]
        print(f"\n{'instr/tick':>10} {'share':>6}  source line")
        for where, n in by_line.most_common(a.top):
            print(f"{n / counted:10.1f} {100 * n / total:5.1f}%  {where}")


if __name__ == "__main__":
    sys.exit(main())
