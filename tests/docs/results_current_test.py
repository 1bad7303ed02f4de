#!/usr/bin/python3
"""tools/docs/make_results.py --check: this build's fj-sim prints the committed tables of the
short producers (drives, reproduction, interaction, target, firmware_path), and a committed number changed by one in its
last printed digit is reported with the table and line (exit 1).

    results_current_test.py REPO FJ_SIM_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

repo, bin_dir = sys.argv[1], sys.argv[2]
tool = [sys.executable, os.path.join(repo, "tools", "docs", "make_results.py"), "--bin", bin_dir, "--check"]
p = subprocess.run(tool, capture_output=True, text=True)
print(p.stdout + p.stderr)
if p.returncode != 0:
    sys.exit(f"FAIL: the committed results differ from this build's runs (exit {p.returncode})")

with tempfile.TemporaryDirectory() as tmp:
    results = os.path.join(tmp, "results")
    shutil.copytree(os.path.join(repo, "docs", "results"), results)
    path = os.path.join(results, "drives.json")
    data = json.load(open(path))
    row = data["tables"]["drives-measured"]["rows"][1]
    row[1] *= 1.0001  # 0.0373896 -> 0.03739334: the sixth digit moves
    json.dump(data, open(path, "w"))
    p = subprocess.run(tool + ["--results", results, "drives"], capture_output=True, text=True)
    print(p.stderr)
    if p.returncode != 1 or "table drives-measured, line 4" not in p.stderr:
        sys.exit(f"FAIL: a changed committed number was not reported (exit {p.returncode})")
print("PASS")
