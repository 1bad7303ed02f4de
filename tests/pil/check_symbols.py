#!/usr/bin/python3
"""Fails if a linked target image contains heap, exception or RTTI machinery.

Symbols come from `arm-none-eabi-nm -C` of the final image (after --gc-sections), so anything
the program can reach at run time is there: allocation (malloc family, newlib's reentrant _r
variants, _sbrk, operator new/delete), exception throwing and unwinding personality, and RTTI
objects (typeinfo, the __cxxabiv1 class-type vtables). Eigen's own no-malloc check is an
assert, gone in release builds; this check is not.
"""
import argparse
import re
import subprocess

import armtools

EXACT = {"malloc", "free", "realloc", "calloc", "memalign", "posix_memalign", "aligned_alloc",
         "_malloc_r", "_free_r", "_realloc_r", "_calloc_r", "_memalign_r", "_sbrk", "_sbrk_r",
         "sbrk", "__cxa_throw", "__cxa_rethrow", "__cxa_allocate_exception", "__cxa_begin_catch",
         "__cxa_end_catch", "__gxx_personality_v0", "_Unwind_RaiseException", "_Unwind_Resume"}
PREFIXES = ("operator new", "operator delete", "typeinfo for ", "typeinfo name for ",
            "vtable for __cxxabiv1::")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nm", required=True)
    ap.add_argument("--image", required=True)
    a = ap.parse_args()
    armtools.need_tool(a.nm, "arm-none-eabi-nm")
    out = subprocess.run([a.nm, "-C", a.image], check=True, stdout=subprocess.PIPE).stdout.decode()
    bad = []
    count = 0
    for line in out.splitlines():
        m = re.match(r"^(?:[0-9a-f]+\s+)?([A-Za-z])\s+(.+)$", line)
        if not m:
            continue
        count += 1
        name = m.group(2).strip()
        base = name.split("(")[0].strip()
        if base in EXACT or name.startswith(PREFIXES):
            bad.append(line.strip())
    print(f"{a.image}: {count} symbols checked")
    if bad:
        armtools.fail("forbidden symbols in the image:\n  " + "\n  ".join(bad))
    print("ok: no heap, exception or RTTI symbols")


if __name__ == "__main__":
    main()
