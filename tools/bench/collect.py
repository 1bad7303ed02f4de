#!/usr/bin/env python3
"""Collects one `make bench` run into build/bench/results.json, results.md and the jitter PNG.

Inputs (all produced in the same run by tools/bench/run_all.sh): Google Benchmark's JSON of
fj_bench, jitter_<rate>.json from jitter_table.py, sim_speed.json from sim_speed.py, and the
target-cost JSON of the cortex presets' `ctest -L bench` (tests/pil/run_bench.py). Every number
in the Markdown comes from these files; the machine block from the running system.
"""
import argparse
import glob
import json
import os
import platform
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT).stdout.strip()
    except OSError:
        return ""


def machine(load_start, started):
    cpu = ""
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    return {"date_utc": started, "collected_utc": sh(["date", "-u", "+%Y-%m-%dT%H:%M:%SZ"]), "nproc": int(sh(["nproc"]) or 0),
            "kernel": platform.release(), "cpu": cpu, "load_avg_start": load_start,
            "load_avg_end": open("/proc/loadavg").read().split()[:3],
            "git_commit": sh(["git", "rev-parse", "--short", "HEAD"]),
            "git_dirty": bool(sh(["git", "status", "--porcelain", "--untracked-files=no"])),
            "compiler": sh(["c++", "--version"]).splitlines()[0] if sh(["c++", "--version"]) else ""}


def micro(path):
    g = json.load(open(path))
    rows = []
    for b in g["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        unit = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
        rows.append({"name": b["name"], "real_ns": b["real_time"] * unit, "cpu_ns": b["cpu_time"] * unit,
                     "iterations": b["iterations"], "allocs_per_call": b.get("allocs_per_call"),
                     "rig_allocs_per_advance": b.get("rig_allocs_per_advance"),
                     "fault_fraction": b.get("fault_fraction"), "error": b.get("error_message")})
    return {"context": g.get("context", {}), "rows": rows}


def cortex_json(pattern):
    """The cortex presets' JSON files matching build/cortex-*/tests/pil/PATTERN, each with its
    path and write time."""
    rows = []
    for f in sorted(glob.glob(os.path.join(ROOT, "build/cortex-*/tests/pil", pattern))):
        d = json.load(open(f))
        d["file"] = os.path.relpath(f, ROOT)
        d["mtime_utc"] = sh(["date", "-u", "-r", f, "+%Y-%m-%dT%H:%M:%SZ"])
        rows.append(d)
    return rows


def target_cost():
    return cortex_json("bench/target_cost_*.json")


def budgets():
    """The budget tests' footprint_*.json and stack_*.json."""
    return ([dict(d, kind="footprint") for d in cortex_json("bench/footprint_*.json")]
            + [dict(d, kind="stack") for d in cortex_json("bench/stack_*.json")])


def pil_comparisons():
    """The pil tests: the image against fj-sim on the same scenario (comparison.json)."""
    return cortex_json("pil-out/*/comparison.json")


def fmt(v, nd=1):
    if v is None:
        return ">=400"
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


def markdown(r):
    m = r["machine"]
    out = [f"Run `{r['run_name']}`: started {m['date_utc']}, {m['cpu']}, nproc {m['nproc']}, kernel {m['kernel']}, "
           f"{m['compiler']}, commit {m['git_commit']}{' + uncommitted changes' if m['git_dirty'] else ''}; "
           f"load average {' '.join(m['load_avg_start'])} at start, {' '.join(m['load_avg_end'])} at end.", ""]
    out += ["### Micro-benchmarks (fj_bench, Google Benchmark)", "",
            "| benchmark | ns/call (wall) | ns/call (CPU) | heap allocs/call | note |", "|---|---|---|---|---|"]
    for b in r["micro"]["rows"]:
        note = []
        if b["rig_allocs_per_advance"] is not None:
            note.append(f"rig allocs/advance {b['rig_allocs_per_advance']:.3f} (not timed)")
        if b["name"].endswith("/manual_time"):
            note.append("wall = the tick alone (manual timing); CPU includes the untimed rig advance")
        if b["fault_fraction"]:
            note.append(f"faulted steps {b['fault_fraction']:.3f}")
        if b["error"]:
            note.append(b["error"])
        a = b["allocs_per_call"]
        out.append(f"| `{b['name']}` | {b['real_ns']:.0f} | {b['cpu_ns']:.0f} | "
                   f"{'' if a is None else ('0' if a == 0 else f'{a:.3f}')} | {'; '.join(note)} |")
    out += ["", "### Loop jitter: wake-up latency (actual - scheduled) [us]", "",
            "| rate | tool | scheduling | min | p50 | p99 | p99.9 | max | samples | >= 400 us |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for j in r["jitter"]:
        fj = j["fj_jitter_raw"]
        lat = fj["latency"]
        for when in ("before",):
            c = j["cyclictest"][when]
            if c.get("ran"):
                out.append(f"| {j['rate_hz']} Hz | cyclictest ({when}) | `{c['flags'].split(';')[0].strip()}` | "
                           + " | ".join(fmt(c[k]) for k in ("min", "p50", "p99", "p99.9", "max"))
                           + f" | {c['samples']} | {c['overflow']} |")
        out.append(f"| {j['rate_hz']} Hz | fj-jitter | {fj['sched']}, mlockall {'on' if fj['mlockall'] else 'off'} | "
                   + " | ".join(f"{lat[k] / 1000:.1f}" for k in ("min_ns", "p50_ns", "p99_ns", "p99_9_ns", "max_ns"))
                   + f" | {lat['samples']} | {fj['histogram']['overflow']} |")
        c = j["cyclictest"]["after"]
        if c.get("ran"):
            out.append(f"| {j['rate_hz']} Hz | cyclictest (after) | `{c['flags'].split(';')[0].strip()}` | "
                       + " | ".join(fmt(c[k]) for k in ("min", "p50", "p99", "p99.9", "max"))
                       + f" | {c['samples']} | {c['overflow']} |")
        ratio = j["ratio_fj_over_cyclictest"]
        out.append(f"| {j['rate_hz']} Hz | ratio fj / cyclictest (1 us bins) | | "
                   + " | ".join("n/a" if ratio[k] is None else f"{ratio[k]:.2f}" for k in ("min", "p50", "p99", "p99.9", "max"))
                   + " | | |")
    out += ["", "Tick execution time inside fj-jitter [us] (the work after each wake-up):", "",
            "| rate | part | min | p50 | p99 | p99.9 | max | periods skipped (overrun) | loop state at end |",
            "|---|---|---|---|---|---|---|---|---|"]
    for j in r["jitter"]:
        fj = j["fj_jitter_raw"]
        for part, key in (("firmware tick (FirmwareLoop::tick)", "tick_exec"), ("rig advance (simulated hardware)", "rig_exec")):
            s = fj[key]
            out.append(f"| {j['rate_hz']} Hz | {part} | "
                       + " | ".join(f"{s[k] / 1000:.2f}" for k in ("min_ns", "p50_ns", "p99_ns", "p99_9_ns", "max_ns"))
                       + f" | {fj['skipped_periods']} | {fj['loop_final_state']} |")
    by_name = {m["name"]: m for m in r["micro"]["rows"]}
    series = [("plant derivative", "BM_PlantDerivative<{}>", "TwoLinkPlanarArm<double>", "SerialChain<double, {}>"),
              ("plant RK4 step", "BM_PlantRk4Step<{}>", "TwoLinkPlanarArm<double>", "SerialChain<double, {}>"),
              ("nonadaptive step", "BM_ArmNonadaptiveStep<{}>", "TwoLinkPlanarArm<double>", "Chain<{}>"),
              ("adaptive step", "BM_ArmAdaptiveStep<{}>", "TwoLinkPlanarArm<double>", "Chain<{}>"),
              ("passivity_based step", "BM_ArmPassivityStep<{}>", "TwoLinkPlanarArm<double>", "Chain<{}>"),
              ("adaptive_passivity step", "BM_ArmAdaptivePassivityStep<{}>", "TwoLinkPlanarArm<double>", "Chain<{}>")]
    if any(pat.format(hand) in by_name for _, pat, hand, _ in series):
        def cpu(name):
            m = by_name.get(name)
            return m["cpu_ns"] if m else None
        def cell(v):
            return f"{v:.0f}" if v is not None else ""
        out += ["", "### The generic serial chain beside the hand-written two-link arm (fj_bench, CPU ns per call)", "",
                "| benchmark | hand-written 2-link | chain, N = 2 | chain 2 / hand-written (goal 1.5) | N = 3 | N = 7 |",
                "|---|---|---|---|---|---|"]
        for label, pat, hand, chain in series:
            h, c2 = cpu(pat.format(hand)), cpu(pat.format(chain.format(2)))
            ratio = f"{c2 / h:.1f}" if h and c2 else ""
            out.append(f"| {label} | {cell(h)} | {cell(c2)} | {ratio} | {cell(cpu(pat.format(chain.format(3))))} | "
                       f"{cell(cpu(pat.format(chain.format(7))))} |")
    s = r["sim_speed"]
    out += ["", f"### Simulation speed (fj-sim, firmware path, median of {s['repeats']} runs)", "",
            "| series | scenario | simulated s | plant substeps | wall s | real-time factor | wall us per simulated ms |",
            "|---|---|---|---|---|---|---|"]
    def srow(series, name, x):
        return (f"| {series} | {name} | {x['simulated_s']:g} | {x['plant_substeps']} | {x['wall_time_s_median']:.3f} | "
                f"{x['real_time_factor']:.1f} | {x['wall_us_per_simulated_ms']:.2f} |")
    for case, x in s["cases"].items():
        out.append(srow("paper case", case, x))
    for x in s["duration_series"]:
        out.append(srow("duration", "paper-case1", x))
    for x in s["substeps_series"]:
        out.append(srow("plant step", "paper-case1 variant", x))
    rk4 = next((m for m in r["micro"]["rows"] if m["name"] == "BM_PlantRk4Step<TwoLinkPlanarArm<double>>"), None)
    if rk4:
        n = s["cases"]["paper-case1"]["plant_substeps"]
        us = rk4["cpu_ns"] * n / 1e3
        out += ["", f"The plant alone bounds the real-time factor: `BM_PlantRk4Step<TwoLinkPlanarArm<double>>` "
                f"({rk4['cpu_ns']:.0f} ns CPU) x {n} substeps = {us:.2f} us per simulated ms, "
                f"at most {1e3 / us:.0f}x real time with no law, loop or trace at all."]
    v = s.get("versus_numpy")
    if v:
        def ratio(x):
            return f"{x:.0f}x" if x is not None else "not reported (traces differ)"
        out += ["", f"### fj-sim against a plain numpy script (whole processes, {v['scenario']}, 20 s simulated)", "",
                "`tools/bench/numpy_rk4.py`: the same arm, law, rate, RK4 substeps and trace columns in numpy. "
                f"Its trace matches fj-sim's direct path to {v['max_abs_link_difference_rad']:.1e} rad (link angles, every tick).", "",
                "| process | wall s (median) | runs | numpy / this |", "|---|---|---|---|",
                f"| numpy_rk4.py | {v['numpy_s']:.2f} | {v['repeats_numpy']} | |",
                f"| fj-sim --path direct | {v['fj_sim_direct_s']:.3f} | {v['repeats_fj_sim']} | {ratio(v['ratio_direct'])} |",
                f"| fj-sim --path firmware | {v['fj_sim_firmware_s']:.3f} | {v['repeats_fj_sim']} | {ratio(v['ratio_firmware'])} |"]
    out += ["", "### Target cost (QEMU -icount, from the cortex presets' ctest)", ""]
    for line in r.get("target_presets", []):
        out.append(f"- preset {line}")
    if any("FAILED" in line for line in r.get("target_presets", [])):
        out.append("- A preset failed in this run: the rows below are the JSON files already on disk, "
                   "from the run at their write time (last column), not from this run.")
    out += ["",
            "| core (machine) | scalar | scenario | instructions/tick mean | max | min | max rate, 50 % headroom | file written |",
            "|---|---|---|---|---|---|---|---|"]
    for t in r["target_cost"]:
        out.append(f"| {t['core']} ({t['machine']}) | {t['scalar']} | {t['scenario']} | {t['instructions_per_tick_mean']:.0f} | "
                   f"{t['instructions_per_tick_max']:.0f} | {t['instructions_per_tick_min']:.0f} | "
                   f"{t['max_loop_rate_hz_with_headroom'] / 1000:.1f} kHz at {t['stated_clock_hz'] / 1e6:.0f} MHz | {t['mtime_utc']} |")
    pc = r.get("pil_comparisons", [])
    if pc:
        out += ["", "### The image against the host (the pil tests, firmware path on both sides; limits in "
                "`tests/pil/pil_tolerances.json`)", "",
                f"Largest differences over the first {pc[0]['close_ticks']} ticks, and the k = 0 events of the "
                "whole run (image = host).", "",
                "| core | scalar | scenario | link error [rad] | torque [N m] | k | k = 0 events | file written |",
                "|---|---|---|---|---|---|---|---|"]
        for d in pc:
            c = d["close_max_abs_diff"]
            el = max(v for k, v in c.items() if k.startswith("el_"))
            tau = max(v for k, v in c.items() if k.startswith("tau_"))
            ki, kh = d["image"].get("k_zero_events"), d["host"].get("k_zero_events")
            kz = f"{ki} = {kh}" if ki == kh else f"{ki} != {kh}"
            kd = f"{c['k']:.1e}" if "k" in c else ""
            out.append(f"| {d['core']} | {d['scalar']} | {d['scenario']} | {el:.1e} | {tau:.1e} | {kd} | {kz} | {d['mtime_utc']} |")
    b = r.get("budgets", [])
    if b:
        out += ["", "### Budgets (the cortex presets' budget tests; limits in `tests/pil/budgets.json`)", "",
                "| core | image | flash B (budget) | RAM B (budget) | file written |", "|---|---|---|---|---|"]
        for d in (x for x in b if x["kind"] == "footprint"):
            out.append(f"| {d['core']} | {d['image']} | {d['flash_bytes']} ({d['flash_budget_bytes']}) | "
                       f"{d['ram_bytes']} ({d['ram_budget_bytes']}) | {d['mtime_utc']} |")
        out += ["", "| core | image | tick stack B, incl. the 108 B exception frame (budget) | file written |",
                "|---|---|---|---|"]
        for d in (x for x in b if x["kind"] == "stack"):
            out.append(f"| {d['core']} | {d['image']} | {d['tick_stack_bytes']} ({d['tick_stack_budget_bytes']}) | "
                       f"{d['mtime_utc']} |")
    return "\n".join(out) + "\n"


def plot(r, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(r["jitter"]), figsize=(6 * len(r["jitter"]), 4.2), squeeze=False)
    for ax, j in zip(axes[0], r["jitter"]):
        series = [("fj-jitter", j["fj_jitter_raw"]["histogram"]["counts"])]
        for when in ("before", "after"):
            c = j["cyclictest"][when]
            if c.get("ran"):
                series.append((f"cyclictest ({when})", c["counts"]))
        for label, counts in series:
            ax.step(range(len(counts)), [max(v, 0.5) for v in counts], where="post", label=label)
        ax.set_yscale("log")
        ax.set_ylim(bottom=0.8)
        ax.set_xlabel("wake-up latency [us] (1 us bins; >= 400 us not shown)")
        ax.set_ylabel("count")
        ax.set_title(f"{j['rate_hz']} Hz, {r['run_name']}")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--run-name", required=True)
    ap.add_argument("--load-start", default="")
    ap.add_argument("--started", default="", help="UTC time the run started (run_all.sh)")
    a = ap.parse_args()
    r = {"run_name": a.run_name, "machine": machine(a.load_start.split()[:3], a.started),
         "micro": micro(os.path.join(a.dir, "fj_bench.json")),
         "jitter": [json.load(open(f)) for f in sorted(glob.glob(os.path.join(a.dir, "jitter/jitter_*.json")),
                                                        key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))],
         "sim_speed": json.load(open(os.path.join(a.dir, "sim/sim_speed.json"))),
         "target_cost": target_cost(),
         "budgets": budgets(),
         "pil_comparisons": pil_comparisons(),
         "target_presets": (open(os.path.join(a.dir, "target_presets.txt")).read().splitlines()
                            if os.path.exists(os.path.join(a.dir, "target_presets.txt")) else [])}
    json.dump(r, open(os.path.join(a.dir, "results.json"), "w"), indent=1)
    open(os.path.join(a.dir, "results.md"), "w").write(markdown(r))
    plot(r, os.path.join(a.dir, "jitter_histograms.png"))
    print(f"bench: wrote {a.dir}/results.json, results.md, jitter_histograms.png")


if __name__ == "__main__":
    main()
