"""Parses cyclictest's -h output (rt-tests) and derives order statistics from a 1 us histogram.

cyclictest -h N -q prints N lines "BIN COUNT" (bin i = latency of i us, truncated) after
"# Histogram", then "# Min Latencies:", "# Avg Latencies:", "# Max Latencies:" and
"# Histogram Overflows:" (latencies >= N us). cyclictest prints no percentiles; they are taken
here from the histogram, nearest rank, so they are whole microseconds; a percentile that falls
among the overflows is reported as None (unknown, >= N us).
"""
import math
import re


def parse(text):
    counts = []
    summary = {}
    for line in text.splitlines():
        m = re.match(r"^(\d+)\s+(\d+)\s*$", line)
        if m:
            counts.append(int(m.group(2)))
            continue
        m = re.match(r"^# (Total|Min Latencies|Avg Latencies|Max Latencies|Histogram Overflows):\s+(\d+)", line)
        if m:
            summary[m.group(1)] = int(m.group(2))
    if not counts:
        return None
    return {
        "counts": counts,
        "overflow": summary.get("Histogram Overflows", 0),
        "min_us": summary.get("Min Latencies"),
        "avg_us": summary.get("Avg Latencies"),
        "max_us": summary.get("Max Latencies"),
    }


def percentile_us(counts, overflow, p):
    total = sum(counts) + overflow
    if total == 0:
        return None
    rank = max(1, math.ceil(p / 100.0 * total))
    seen = 0
    for us, c in enumerate(counts):
        seen += c
        if seen >= rank:
            return us
    return None
