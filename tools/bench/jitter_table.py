#!/usr/bin/env python3
"""Side by side: cyclictest before, fj-jitter, cyclictest after, at one rate; ratio fj / cyclictest.

The ratio uses the mean of the before and after cyclictest runs for each statistic. For a like-
for-like comparison fj-jitter's statistics are recomputed from its 1 us histogram exactly as
cyclictest's are (whole microseconds, nearest rank; a percentile among the >= 400 us overflows
is unknown, shown as ">=400", and has no ratio); its exact ns figures stay in its JSON.
"""
import argparse
import json
import os

from cyclictest_histogram import parse, percentile_us

STATS = [("min", None), ("p50", 50), ("p99", 99), ("p99.9", 99.9), ("max", None)]


def from_hist(counts, overflow, min_us, max_us):
    row = {"min": min_us, "max": max_us}
    for name, p in STATS:
        if p is not None:
            row[name] = percentile_us(counts, overflow, p)
    row["samples"] = sum(counts) + overflow
    row["overflow"] = overflow
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rate-hz", type=int, required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    fj = json.load(open(os.path.join(a.dir, f"fj_jitter_{a.rate_hz}.json")))
    lat = fj["latency"]
    ours = from_hist(fj["histogram"]["counts"], fj["histogram"]["overflow"],
                     lat["min_ns"] // 1000, lat["max_ns"] // 1000)
    result = {"rate_hz": a.rate_hz, "fj_jitter": ours, "fj_jitter_raw": fj, "cyclictest": {}}
    for when in ("before", "after"):
        base = os.path.join(a.dir, f"cyclictest_{a.rate_hz}_{when}")
        flags = open(base + ".flags").read().strip() if os.path.exists(base + ".flags") else ""
        h = parse(open(base + ".txt").read()) if os.path.exists(base + ".txt") else None
        if h is None:
            result["cyclictest"][when] = {"flags": flags, "ran": False}
            continue
        row = from_hist(h["counts"], h["overflow"], h["min_us"], h["max_us"])
        row.update({"flags": flags, "ran": True, "avg_us": h["avg_us"], "counts": h["counts"]})
        result["cyclictest"][when] = row
    ratio = {}
    for name, _ in STATS:
        refs = [result["cyclictest"][w].get(name) for w in ("before", "after")
                if result["cyclictest"][w].get("ran")]
        refs = [r for r in refs if r is not None]
        ref = sum(refs) / len(refs) if refs else None
        ratio[name] = (ours[name] / ref) if (ref and ours[name] is not None) else None
    result["ratio_fj_over_cyclictest"] = ratio
    json.dump(result, open(a.out, "w"), indent=1)

    def cell(v):
        return ">=400" if v is None else str(v)
    print(f"wake-up latency at {a.rate_hz} Hz [us]   (fj-jitter: {fj['sched']}, mlockall {fj['mlockall']},"
          f" skipped periods {fj['skipped_periods']})")
    print(f"{'stat':8} {'cyclictest before':>18} {'fj-jitter':>10} {'cyclictest after':>17} {'ratio':>7}")
    for name, _ in STATS:
        b = result["cyclictest"]["before"].get(name)
        f = result["cyclictest"]["after"].get(name)
        r = ratio[name]
        print(f"{name:8} {cell(b):>18} {cell(ours[name]):>10} {cell(f):>17} {('%.2f' % r) if r else 'n/a':>7}")
    exact = {k: fj["latency"][k] / 1000.0 for k in ("min_ns", "p50_ns", "p99_ns", "p99_9_ns", "max_ns")}
    print("fj-jitter exact [us]: " + ", ".join(f"{k[:-3]} {v:.1f}" for k, v in exact.items()))
    for w in ("before", "after"):
        print(f"cyclictest {w}: {result['cyclictest'][w].get('flags', '')}")


if __name__ == "__main__":
    main()
