"""Shared helpers of the tests/pil scripts: QEMU runs, skip handling, and a call graph of a
linked Arm image from its disassembly (arm-none-eabi-objdump -d).

The call graph is built from the final image, so it reflects inlining, tail calls and the
library code actually linked: an edge is a `bl`/`blx <label>` to a function start, or a `b`/
`b.w` (tail call) to the start of another function. Indirect calls (`blx rN`, `bx rN` other
than `bx lr`, loads into pc) cannot be followed and are reported, so a caller can refuse them.
"""
import os
import re
import shutil
import subprocess
import sys

SKIP = 77  # ctest SKIP_RETURN_CODE of the pil tests


def skip(reason):
    print(f"SKIPPED: {reason}")
    sys.exit(SKIP)


def fail(reason):
    print(f"FAILED: {reason}")
    sys.exit(1)


def need_tool(path, what):
    if not path or (shutil.which(path) is None and not os.path.exists(path)):
        skip(f"{what} not found ({path!r}); run toolchain/setup.sh")
    return path


def run_qemu(qemu, machine, icount_shift, image, timeout_s=300):
    """Runs a bare-metal image to its semihosting exit; returns (status, output text).

    -icount shift=N makes virtual time advance 2^N ns per instruction (deterministic runs and
    instruction counting through SysTick); sleep=off lets idle (WFI) time pass instantly.
    Semihosting console output arrives on QEMU's stderr, so both streams are captured."""
    need_tool(qemu, "qemu-system-arm")
    cmd = [qemu, "-M", machine, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", "enable=on,target=native",
           "-icount", f"shift={icount_shift},sleep=off", "-kernel", image]
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode("utf-8", "replace")
        fail(f"QEMU did not exit within {timeout_s} s: {' '.join(cmd)}\n{out[-2000:]}")
    return p.returncode, p.stdout.decode("utf-8", "replace")


FUNC_RE = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSN_RE = re.compile(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$")
TARGET_RE = re.compile(r"^[0-9a-f]+ <([^>+]+)(\+0x[0-9a-f]+)?>")


class Function:
    def __init__(self, name, address):
        self.name = name
        self.address = address
        self.insns = []  # (mnemonic, operands)
        self.calls = set()
        self.indirect = []  # instruction text of calls/jumps that cannot be followed


def disassemble(objdump, image):
    need_tool(objdump, "arm-none-eabi-objdump")
    text = subprocess.run([objdump, "-d", "--no-show-raw-insn", image], check=True,
                          stdout=subprocess.PIPE).stdout.decode("utf-8", "replace")
    funcs = {}
    cur = None
    for line in text.splitlines():
        m = FUNC_RE.match(line)
        if m:
            cur = Function(m.group(2), int(m.group(1), 16))
            funcs[cur.name] = cur
            continue
        m = INSN_RE.match(line)
        if m and cur is not None:
            cur.insns.append((m.group(2), m.group(3).split("@")[0].split(";")[0].strip()))
    for f in funcs.values():
        for mnem, ops in f.insns:
            base = mnem.split(".")[0]
            t = TARGET_RE.match(ops)
            if base in ("bl", "blx") and t:
                f.calls.add(t.group(1))
            elif base == "b" and t and t.group(1) != f.name and t.group(2) is None:
                f.calls.add(t.group(1))  # tail call
            elif base == "blx" or (base == "bx" and ops != "lr"):
                f.indirect.append(f"{mnem} {ops}")
            elif base in ("ldr", "mov") and ops.split(",")[0].strip() == "pc" and \
                    not re.match(r"pc, \[sp\], #\d+$", ops):  # `ldr pc, [sp], #N`: pop pc, a return
                f.indirect.append(f"{mnem} {ops}")
    return funcs


def reachable(funcs, root):
    """Functions reachable from `root` (inclusive), in discovery order; missing names kept."""
    if root not in funcs:
        fail(f"root function {root} not in the image")
    seen, order, stack = set(), [], [root]
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        order.append(n)
        if n in funcs:
            stack.extend(sorted(funcs[n].calls))
    return order
