#!/usr/bin/env python3
"""Pastes build/bench/results.md into docs/benchmarks.md between the bench:results markers, so
the published table is the run's file verbatim (no number typed by hand). Usage:
  tools/bench/paste_results.py [build/bench/results.md] [docs/benchmarks.md]
"""
import sys

src = sys.argv[1] if len(sys.argv) > 1 else "build/bench/results.md"
doc = sys.argv[2] if len(sys.argv) > 2 else "docs/benchmarks.md"
BEGIN, END = "<!-- bench:results begin (tools/bench/paste_results.py) -->", "<!-- bench:results end -->"
text = open(doc).read()
i, j = text.find(BEGIN), text.find(END)
if i < 0 or j < i:
    sys.exit(f"paste_results: {doc}: markers not found")
open(doc, "w").write(text[: i + len(BEGIN)] + "\n" + open(src).read() + text[j:])
print(f"paste_results: {src} -> {doc}")
