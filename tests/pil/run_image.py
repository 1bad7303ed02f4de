#!/usr/bin/python3
"""Runs a target image under QEMU and checks its exit status and output.

Usage: run_image.py --qemu Q --machine M --icount-shift N --image ELF --expect-status S
                    --expect-output TEXT
"""
import argparse

import armtools


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--machine", required=True)
    ap.add_argument("--icount-shift", type=int, default=0)
    ap.add_argument("--image", required=True)
    ap.add_argument("--expect-status", type=int, required=True)
    ap.add_argument("--expect-output", required=True)
    a = ap.parse_args()
    status, out = armtools.run_qemu(a.qemu, a.machine, a.icount_shift, a.image, timeout_s=120)
    print(out[-4000:])
    if status != a.expect_status:
        armtools.fail(f"exit status {status}, expected {a.expect_status}")
    if a.expect_output not in out:
        armtools.fail(f"output lacks {a.expect_output!r}")
    print(f"ok: status {status}, output has {a.expect_output!r}")


if __name__ == "__main__":
    main()
