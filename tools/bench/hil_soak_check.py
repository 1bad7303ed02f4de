#!/usr/bin/python3
"""The lockstep soak's verdict: a fj-hil lockstep run against fj-sim's firmware path on the same
scenario file (hil_soak.sh makes both).

  hil_soak_check.py --hil DIR --sim DIR --duration S [--max-rss-growth-kib K] [--result FILE]

Asserts, reading both trace.csv files row by row (never the whole file in memory):
  - every tick is a row: both traces have duration / period rows, as the summaries' "ticks";
  - at every tick every common column agrees to <= 1e-9 (NaN where both are NaN);
  - the same counters (frames, rejections, resumes and recoveries requested, supervisor
    transitions) and the same final state;
  - the same injected faults (kind, run tick, joint, frames and their ids);
  - resident memory is flat: VmRSS at the end minus VmRSS at 10 % of the run, for fj-controller,
    fj-plant and fj-sim, below --max-rss-growth-kib (default 1024).
Prints the measured numbers (and writes them to --result as JSON). Exit 0: passed; 1: failed;
77: SKIPPED (the HIL run is missing).
"""
import argparse
import collections
import csv
import json
import math
import os
import sys

TOL = 1e-9
FIRMWARE_KEYS = ("boot_ticks", "frames_received", "frames_accepted", "frames_rejected", "frames_sent",
                 "link_frames_lost", "missed_ticks", "torque_saturated_ticks", "torque_slew_limited_ticks",
                 "bridged_samples", "max_bridged_age_ticks", "bus_frames_dropped", "final_state", "latched_fault")
POLICY_KEYS = ("resumes_requested", "recoveries_requested", "supervisor_transitions")


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def compare_traces(hil_csv, sim_csv):
    """(rows of the HIL trace, rows of fj-sim's, max |difference|, where) over the common columns."""
    with open(hil_csv, newline="") as fh, open(sim_csv, newline="") as fs:
        rh, rs = csv.reader(fh), csv.reader(fs)
        hc, sc = next(rh), next(rs)
        common = [c for c in hc if c in sc]
        if len(common) < 10:
            fail("the traces share only %s" % common)
        hi = [hc.index(c) for c in common]
        si = [sc.index(c) for c in common]
        worst, where, n_h, n_s = 0.0, None, 0, 0
        for row_h in rh:
            n_h += 1
            row_s = next(rs, None)
            if row_s is None:
                continue
            n_s += 1
            for c, i, j in zip(common, hi, si):
                h, f = float(row_h[i]), float(row_s[j])
                if math.isnan(h) or math.isnan(f):
                    if math.isnan(h) != math.isnan(f):
                        fail("row %d, column %s: HIL %r, fj-sim %r (NaN in one only)" % (n_h - 1, c, h, f))
                    continue
                d = abs(h - f)
                if d > worst:
                    worst, where = d, (n_h - 1, c)
        n_s += sum(1 for _ in rs)
    return n_h, n_s, worst, where, common


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hil", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--max-rss-growth-kib", type=int, default=1024)
    ap.add_argument("--min-faults", type=int, default=1)
    ap.add_argument("--result")
    a = ap.parse_args()
    if not os.path.exists(os.path.join(a.hil, "summary.json")):
        print("SKIPPED: no HIL soak run in %s (the guest could not start?)" % a.hil)
        sys.exit(77)
    s = json.load(open(os.path.join(a.hil, "summary.json")))
    ref = json.load(open(os.path.join(a.sim, "summary.json")))
    if s.get("hil_error"):
        fail("fj-hil: %s" % s["hil_error"])
    period = s["params"]["control"]["period_s"]
    ticks = int(round(a.duration / period))

    n_h, n_s, worst, where, common = compare_traces(os.path.join(a.hil, "trace.csv"), os.path.join(a.sim, "trace.csv"))
    print("rows: HIL %d, fj-sim %d, ticks %d (summaries: HIL %d, fj-sim %d)" % (n_h, n_s, ticks, s["ticks"], ref["ticks"]))
    if not (n_h == n_s == ticks == s["ticks"] == ref["ticks"]):
        fail("every tick must be a row in both traces")
    if ref["diverged"]:
        fail("fj-sim's run stopped: %s" % ref["diverged_reason"])
    print("compared %d rows x %d columns: max |HIL - fj-sim| = %.3g%s" % (
        n_h, len(common), worst, " at row %d, %s" % where if where else ""))
    if worst > TOL:
        fail("the HIL trace differs from fj-sim's firmware path by %.3g (> %g)" % (worst, TOL))

    hf, sf, loop = s["firmware"], ref["firmware"], s["loop"]
    bad = {k: (hf[k], sf[k]) for k in FIRMWARE_KEYS if hf[k] != sf[k]}
    bad.update({k: (loop[k], sf[k]) for k in POLICY_KEYS if loop[k] != sf[k]})
    if bad:
        fail("counters differ (HIL, fj-sim): %s" % bad)
    counters = {k: sf[k] for k in FIRMWARE_KEYS + POLICY_KEYS}
    print("the same counters: %s" % counters)

    injected, ref_injected = s["plant"]["faults_injected"], sf.get("faults_injected", [])
    strip = lambda fs: [{k: v for k, v in f.items() if k != "at_s"} for f in fs]
    if strip(injected) != strip(ref_injected):
        fail("injected faults differ:\n HIL    %s\n fj-sim %s" % (injected, ref_injected))
    kinds = collections.Counter(f["fault"] for f in injected)
    print("the same %d faults injected: %s" % (len(injected), dict(kinds)))
    if len(injected) < a.min_faults:
        fail("only %d faults injected (expected at least %d)" % (len(injected), a.min_faults))

    rss = {"fj-controller": loop["resident_memory"], "fj-plant": s["plant"]["resident_memory"],
           "fj-sim": ref["resident_memory"]}
    for who, r in rss.items():
        print("%s: VmRSS %d KiB at 10 %%, %d KiB at the end (growth %d KiB)" % (
            who, r["vmrss_kib_at_10_percent"], r["vmrss_kib_at_end"], r["growth_kib"]))
        if r["vmrss_kib_at_10_percent"] < 0 or r["vmrss_kib_at_end"] < 0:
            fail("%s: VmRSS not measured" % who)
        if r["growth_kib"] >= a.max_rss_growth_kib:
            fail("%s: resident memory grew by %d KiB (bound %d KiB)" % (who, r["growth_kib"], a.max_rss_growth_kib))
    print("fj-hil: VmRSS %s KiB after the join" % s["hil"].get("vmrss_kib_after_join"))
    result = {"ticks": ticks, "rows": n_h, "max_abs_diff": worst, "faults": dict(kinds), "faults_total": len(injected),
              "counters": counters, "resident_memory_kib": rss,
              "fj_hil_vmrss_kib_after_join": s["hil"].get("vmrss_kib_after_join"),
              "wall_time_s": s["wall_time_s"], "rms_error_rad": s["rms_error_rad"],
              "max_rss_growth_kib": a.max_rss_growth_kib}
    if a.result:
        with open(a.result, "w") as f:
            json.dump(result, f, indent=2)
    print("PASS: %d ticks, %d faults, max |HIL - fj-sim| %.3g, %.0f s wall" % (ticks, len(injected), worst, s["wall_time_s"]))


if __name__ == "__main__":
    main()
