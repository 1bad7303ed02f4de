#!/usr/bin/python3
"""Worst-case stack of the loop tick's call tree, against budgets.json.

Method (docs/porting.md, "Stack budget"):
  - Frame sizes: for code we compile, GCC's own numbers from -fcallgraph-info=su (the .ci
    files next to the objects; the same numbers as -fstack-usage's .su), keyed by assembler
    name. A frame GCC marks "dynamic" (not bounded) fails the check. For library code
    (newlib's libm/libc, libgcc), which has no .su, the frame is read from the function's
    body: the sum of all its stack-pointer decrements (push/stmdb: 4 B per register; vpush:
    8 B per d, 4 B per s register; sub sp, #N; str ... [sp, #-N]!), an upper bound that is
    safe for shrink-wrapped code. Moving sp down by a register (a VLA, alloca) fails.
  - Call edges: from the linked image's disassembly (armtools.disassemble), so inlining and
    tail calls are as built. Recursion or an indirect call in the tree fails the check.
  - Worst case = the heaviest root-to-leaf path, plus the exception entry frame of the
    interrupt (the tick runs in SysTick): 26 words with FP context (r0-r3, r12, lr, pc, xPSR,
    s0-s15, FPSCR, reserved) = 104 B, plus 4 B of alignment padding = 108 B (Armv7-M ARM B1.5.7).
  - The main-stack reservation of the linker script must hold the background's worst path
    (Reset_Handler, with the static constructors as its callees) plus the tick's, since the
    tick can preempt the background at its deepest point.
Limits: a call through a pointer cannot be followed (the check fails instead of guessing);
library frames are upper bounds (alternative paths summed), so the total may over-state the
worst case by a few words; it never under-states it for code whose calls are all direct.
"""
import argparse
import glob
import json
import os
import re
import subprocess

import armtools

EXCEPTION_FRAME_BYTES = 108
CI_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')


def ci_frames(dirs):
    frames = {}
    for d in dirs:
        for path in glob.glob(os.path.join(d, "**", "*.ci"), recursive=True):
            with open(path, encoding="utf-8", errors="replace") as f:
                for m in CI_NODE.finditer(f.read()):
                    title, label = m.groups()
                    s = re.search(r"(\d+) bytes \(([^)]*)\)", label)
                    if s:
                        frames[title.rsplit(":", 1)[-1]] = (int(s.group(1)), s.group(2))
    return frames


def reg_count(reglist):
    n = 0
    for part in reglist.strip("{} ").split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(b[1:]) - int(a[1:]) + 1
        elif part:
            n += 1
    return n


def prologue_frame(func):
    """Upper bound of a library function's frame: the sum of every stack-pointer decrement in
    its body (shrink-wrapped code pushes after early-exit branches, so a prologue-only scan
    under-counts; summing alternative paths over-counts, which is the safe side)."""
    total = 0
    for mnem, ops in func.insns:
        base = mnem.split(".")[0]
        if base == "push" or (base == "stmdb" and ops.startswith("sp!")):
            total += 4 * reg_count(ops[ops.index("{"):])
        elif base == "vpush":
            regs = ops[ops.index("{"):]
            total += (8 if "d" in regs else 4) * reg_count(regs)
        elif base in ("sub", "subw") and ops.startswith("sp"):
            m = re.search(r"#(\d+)$", ops)
            if not m:
                return None  # sp moved by a register: not bounded statically
            total += int(m.group(1))
        elif base in ("str", "strd") and re.search(r"\[sp, #-(\d+)\]!", ops):
            total += int(re.search(r"\[sp, #-(\d+)\]!", ops).group(1))
    return total


def worst_path(funcs, frames, root, extra_edges, notes):
    memo, active = {}, set()

    def frame(name):
        if name in frames:
            size, kind = frames[name]
            if kind == "dynamic":
                armtools.fail(f"{name}: dynamic stack frame (not bounded)")
            return size, "su"
        if name not in funcs:
            armtools.fail(f"{name}: called but not in the image")
        size = prologue_frame(funcs[name])
        if size is None:
            armtools.fail(f"{name}: stack pointer moved by a register")
        return size, "body"

    def visit(name):
        if name in memo:
            return memo[name]
        if name in active:
            armtools.fail(f"recursion through {name}: stack not bounded")
        active.add(name)
        if name in funcs and funcs[name].indirect and name not in extra_edges:
            armtools.fail(f"{name}: indirect call {funcs[name].indirect}: stack not bounded")
        own, source = frame(name)
        notes[name] = (own, source)
        best = (0, [])
        callees = set(funcs[name].calls if name in funcs else ()) | set(extra_edges.get(name, ()))
        for c in sorted(callees):
            best = max(best, visit(c), key=lambda x: x[0])
        active.discard(name)
        memo[name] = (own + best[0], [name] + best[1])
        return memo[name]

    return visit(root)


def symbol_value(objdump, image, name):
    out = subprocess.run([objdump, "-t", image], check=True, stdout=subprocess.PIPE).stdout.decode()
    for line in out.splitlines():
        parts = line.split()
        if parts and parts[-1] == name:
            return int(parts[0], 16)
    armtools.fail(f"symbol {name} not in {image}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--su-dir", action="append", required=True)
    ap.add_argument("--budgets", required=True)
    ap.add_argument("--core", required=True)
    ap.add_argument("--budget-key", required=True)
    ap.add_argument("--out", required=True)
    # For a PIL image, whose background is the test's simulated hardware (the plant, drives and
    # encoders, which call the bus through hal::CanBus's vtable): bound the tick only.
    ap.add_argument("--tick-only", action="store_true")
    a = ap.parse_args()
    funcs = armtools.disassemble(a.objdump, a.image)
    frames = ci_frames(a.su_dir)
    if not frames:
        armtools.fail(f"no .ci files under {a.su_dir} (built without -fcallgraph-info=su?)")
    notes = {}
    tick_bytes, tick_path = worst_path(funcs, frames, a.root, {}, notes)
    tick_total = tick_bytes + EXCEPTION_FRAME_BYTES
    ctors = sorted(n for n in funcs if n.startswith("_GLOBAL__sub_I_"))
    bg_bytes, bg_path = (0, []) if a.tick_only else worst_path(
        funcs, frames, "Reset_Handler", {"Reset_Handler": ctors}, notes)
    reserved = symbol_value(a.objdump, a.image, "__stack_top") - symbol_value(a.objdump, a.image, "__stack_limit")
    with open(a.budgets, encoding="utf-8") as f:
        budget = json.load(f)["images"][a.core][a.budget_key]["tick_stack_bytes"]
    result = {"image": a.budget_key, "core": a.core, "root": a.root,
              "tick_call_tree_bytes": tick_bytes, "exception_frame_bytes": EXCEPTION_FRAME_BYTES,
              "tick_stack_bytes": tick_total, "tick_stack_budget_bytes": budget,
              "tick_worst_path": [f"{n} ({notes[n][0]} B, {notes[n][1]})" for n in tick_path],
              "background_stack_bytes": bg_bytes,
              "background_worst_path": [f"{n} ({notes[n][0]} B, {notes[n][1]})" for n in bg_path],
              "main_stack_reserved_bytes": reserved}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
    print(json.dumps(result, indent=2))
    if tick_total > budget:
        armtools.fail(f"tick stack {tick_total} B > budget {budget} B")
    if not a.tick_only and bg_bytes + tick_total > reserved:
        armtools.fail(f"background {bg_bytes} B + tick {tick_total} B > reserved main stack {reserved} B")
    print("ok: tick stack within budget and inside the reserved main stack")


if __name__ == "__main__":
    main()
