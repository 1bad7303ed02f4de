#!/usr/bin/python3
"""Flash and RAM of a linked image (arm-none-eabi-size, Berkeley format) against budgets.json.

flash = text + data (code, constants, vector table, and the initial values of .data);
RAM   = data + bss, where bss includes the main-stack reservation (.stack, NOLOAD) of the
linker script, so the stack the tick needs is inside the RAM budget.
"""
import argparse
import json
import os
import subprocess

import armtools


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--budgets", required=True)
    ap.add_argument("--core", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    armtools.need_tool(a.size, "arm-none-eabi-size")
    out = subprocess.run([a.size, "-B", a.image], check=True, stdout=subprocess.PIPE).stdout.decode()
    text, data, bss = (int(v) for v in out.splitlines()[1].split()[:3])
    name = os.path.basename(a.image).removesuffix(".elf")
    with open(a.budgets, encoding="utf-8") as f:
        budget = json.load(f)["images"][a.core][name]
    result = {"image": name, "core": a.core, "text_bytes": text, "data_bytes": data,
              "bss_bytes": bss, "flash_bytes": text + data, "ram_bytes": data + bss,
              "flash_budget_bytes": budget["flash_bytes"], "ram_budget_bytes": budget["ram_bytes"]}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
    print(json.dumps(result, indent=2))
    errors = []
    if result["flash_bytes"] > budget["flash_bytes"]:
        errors.append(f"flash {result['flash_bytes']} B > budget {budget['flash_bytes']} B")
    if result["ram_bytes"] > budget["ram_bytes"]:
        errors.append(f"RAM {result['ram_bytes']} B > budget {budget['ram_bytes']} B")
    if errors:
        armtools.fail("; ".join(errors))
    print("ok: within budget")


if __name__ == "__main__":
    main()
