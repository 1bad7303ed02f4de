#!/usr/bin/python3
"""Fails if the tick's call tree in an M4F image reaches double-precision software floating
point: the AEABI double helpers (__aeabi_d*, __aeabi_*2d), libgcc's *df* routines, or newlib's
double libm entry points (sin, cos, sqrt, ...; the float ones end in f). The FPv4-SP unit has
no double instructions, so a double on the tick path always shows up as one of these calls.
The tree is the image's disassembly from --root (armtools.disassemble); an indirect call
inside it fails the check, since its target cannot be inspected.
"""
import argparse
import re

import armtools

SOFT_DOUBLE = re.compile(r"^(__aeabi_d\w+|__aeabi_\w+2d|__aeabi_d2\w+|__\w*df\w*|"
                         r"(sin|cos|tan|sqrt|exp|log|log10|pow|fabs|atan|atan2|asin|acos|fmod|"
                         r"floor|ceil|copysign|hypot|sincos|scalbn|__ieee754_\w*[^f]|"
                         r"__kernel_(sin|cos|tan|rem_pio2)|__ieee754_rem_pio2))$")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--root", required=True)
    a = ap.parse_args()
    funcs = armtools.disassemble(a.objdump, a.image)
    tree = armtools.reachable(funcs, a.root)
    bad = [n for n in tree if SOFT_DOUBLE.match(n)]
    indirect = [(n, i) for n in tree if n in funcs for i in funcs[n].indirect]
    print(f"{a.root}: {len(tree)} functions in the call tree:\n  " + "\n  ".join(tree))
    if bad:
        armtools.fail(f"double-precision software float on the tick path: {bad}")
    if indirect:
        armtools.fail(f"indirect calls on the tick path (cannot be checked): {indirect}")
    print("ok: no soft-float double on the tick path")


if __name__ == "__main__":
    main()
