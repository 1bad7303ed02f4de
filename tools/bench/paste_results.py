#!/usr/bin/env python3
"""Keeps a `make bench` run as the results of docs/benchmarks.md: copies build/bench/results.md
(and results.json, its numbers) to docs/results/bench/, names the run in docs/results/bench.json,
derives robots.md's target tables from it (tools/docs/make_results.py target), then fills every
marked table with tools/docs/fill_tables.py, so the published tables are the run's file verbatim
(no number typed by hand). Usage:
  tools/bench/paste_results.py [build/bench/results.md]
"""
import json
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build/bench/results.md")
dest = os.path.join(ROOT, "docs/results/bench")
if not os.path.isfile(src):
    print(f"paste_results: {src}: no such file (run make bench first)", file=sys.stderr)
    sys.exit(2)
os.makedirs(dest, exist_ok=True)
shutil.copyfile(src, os.path.join(dest, "results.md"))
run = open(src).readline().strip()
src_json = os.path.join(os.path.dirname(src), "results.json")
if os.path.isfile(src_json):
    shutil.copyfile(src_json, os.path.join(dest, "results.json"))
meta = {"command": "make bench (tools/bench/run_all.sh: tools/bench/collect.py writes build/bench/results.md "
                   "and results.json), then tools/bench/paste_results.py",
        "source": f"build/bench/results.md verbatim; its first line: {run}",
        "tables": {"bench-results": {"doc": "docs/benchmarks.md", "kind": "verbatim",
                                     "file": "docs/results/bench/results.md"}}}
with open(os.path.join(ROOT, "docs/results/bench.json"), "w") as f:
    json.dump(meta, f, indent=1)
    f.write("\n")
# robots.md's target tables are read from the same results (make_results.py target), then every
# marked table is filled.
status = subprocess.call([sys.executable, os.path.join(ROOT, "tools/docs/make_results.py"), "target"])
sys.exit(status or subprocess.call([sys.executable, os.path.join(ROOT, "tools/docs/fill_tables.py")]))
