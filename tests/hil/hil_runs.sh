#!/usr/bin/env bash
# The HIL runs, all in one guest boot (or directly on a host with vcan0), each through fj-hil
# (fj-plant and fj-controller on vcan0) into its own directory under OUT:
#   lockstep/case1, case2          paper-case1 and paper-case2, 6 s at 1 kHz (the trace's
#                                  last 5 s: the error window)
#   lockstep/case1-2s-a, -b        paper-case1, 2 s, twice (byte-identical files)
#   lockstep/cia402                paper-case1-cia402 (CiA 402 drives configured by SDO at boot,
#                                  64 ticks a drive; PDOs and the firmware's SYNC over vcan0), 2 s
#   lockstep/cia402-stored         the same with cia402_boot: none (drives that stored the
#                                  mapping, no SDO), 0.3 s of Run
#   lockstep/iiwa14-cia402         iiwa14-adaptive-cia402: seven CiA 402 drives booted by SDO
#                                  from the tables of their EDS (the scenario's bus file), 0.3 s
#   lockstep/case1-10khz           paper-case1 at 10 kHz (period 100 us, one RK4 substep), 0.5 s
#   lockstep/streamed              paper-case1-streamed: fj-plant's planner streams the sinusoid
#                                  at 100 Hz as waypoint frames over vcan0, 2 s
#   lockstep/canfd                 the same with the link encoders' state in CAN FD frames, 2 s
#   lockstep/iiwa14-tf             torque_feedback on iiwa14-move (7-joint URDF arm), firmware
#                                  path on one bus, 1 s (the emulated guest runs the 7-joint arm at
#                                  about 5 ms a tick: 2 s took 11.4 s of wall time)
#   lockstep/iiwa14-ap-4bus        adaptive_passivity on iiwa14-four-buses: 7 joints over four
#                                  buses, vcan0..vcan3, 1 s
#   lockstep/iiwa14-predict        iiwa14-four-buses-predict: passivity_based at full gains over
#                                  the four buses with delay_compensation: predict, 0.5 s
#   lockstep/case2-ap              adaptive_passivity on paper-case2 (theta from zero), 3 s
#   lockstep/<fault>               paper-case1 with one scenario `faults` entry or hardware
#                                  setting: silence, reboot, drop, latency, glitch, malformed;
#                                  sigint: SIGINT to fj-controller once it reports 1500
#                                  ticks of Run (fj-hil reads the REPORTs off the bus), 30 s run
#   lockstep/dead-plant, dead-controller   one side exits after tick 600 without a word
#   soak/                          the lockstep soak at 3 s (tools/bench/hil_soak.sh --phase run)
#   realtime/clean, realtime/silence   the wall-clock mode (100 Hz in a guest, 1 kHz on a host)
# Every scenario file used is written to OUT/scenarios/ so the checks (check_hil.py, on the
# host afterwards) run fj-sim's firmware path on exactly the same file. This script fails only
# when a run could not be made (fj-hil failed or wrote nothing).
# COMMAND, when given, runs last in the same boot (the CiA 402 candump capture: a guest boot
# is 20-30 s of emulated CPU on a busy machine); its output goes to OUT/extra.log, and its
# verdict to the test that checks what it made (not to this script's exit status).
#   hil_runs.sh BIN_DIR SCENARIO_DIR OUT [COMMAND ARGS...]
set -uo pipefail
bin=$1; scen_dir=$2; out=$3
shift 3
rm -rf "$out"; mkdir -p "$out/scenarios" "$out/lockstep" "$out/realtime"
if [ "${FJ_IN_UML:-0}" = 1 ]; then echo "guest ${FJ_GUEST:-uml}" > "$out/where"; else echo host > "$out/where"; fi
py=/usr/bin/python3

# variant NAME BASE PYTHON: $out/scenarios/NAME.yaml is host_sim/scenarios/BASE.yaml renamed,
# then edited by PYTHON (on the text s). Queued, then written by one python3 (make_variants): a
# python3 start costs about 0.6 s in the emulated guest.
specs=$out/scenarios/specs
: > "$specs"
variant() { printf '%s\0%s\0%s\0' "$1" "$2" "$3" >> "$specs"; }
make_variants() {
  "$py" - "$scen_dir" "$out/scenarios" "$specs" <<'PY'
import sys
scen_dir, out_dir, specs = sys.argv[1:4]
fields = open(specs).read().split('\0')[:-1]
for i in range(0, len(fields), 3):
    name, base, code = fields[i:i + 3]
    s = open('%s/%s.yaml' % (scen_dir, base)).read()
    s = s.replace('\nname: ', '\nname: %s  # from ' % name, 1) if '\nname: ' in s else s.replace('name: ', 'name: %s  # from ' % name, 1)
    exec(code)
    open('%s/%s.yaml' % (out_dir, name), 'w').write(s)
PY
}
hw='s = s.replace("hardware:\n", "hardware:\n" + extra, 1) if "hardware:\n" in s else s + "hardware:\n" + extra'
# law X: the controller section replaced by `type: X` and the lines in `more` (a law's defaults).
law() { echo 'import re; s = re.sub(r"\ncontroller:\n(?:[ #].*\n|\n)*", "\ncontroller:\n  type: '"$1"'\n'"${2:-}"'", s, count=1); s = s.replace("\npath: direct", "\npath: firmware")'; }
variant case1 paper-case1 ''
variant case2 paper-case2 ''
variant cia402 paper-case1-cia402 ''
variant cia402-stored paper-case1-cia402 'import re; s = re.sub(r"\n  cia402_boot_bus: .*", "", s.replace("\n  cia402_boot: sdo", "\n  cia402_boot: none", 1), count=1); assert "\n  cia402_boot: none" in s and "cia402_boot_bus" not in s'
variant streamed paper-case1-streamed ''
variant iiwa14-cia402 iiwa14-adaptive-cia402 ''
variant iiwa14-tf iiwa14-move "$(law torque_feedback)"
variant iiwa14-ap-4bus iiwa14-four-buses "$(law adaptive_passivity)"
variant iiwa14-predict iiwa14-four-buses-predict ''
variant case2-ap paper-case2 "$(law adaptive_passivity '  theta_hat0: [0, 0, 0, 0, 0]\n')"
# The link encoders' state as CAN FD frames (bit-rate switch, 5 Mbit/s data phase), over vcan0.
variant canfd paper-case1-streamed 'extra = "  link_encoder_frames: can_fd\n  bus_data_bitrate_bps: 5000000\n"; '"$hw"
variant case1-10khz paper-case1 \
  's = s.replace("period_s: 0.001", "period_s: 0.0001").replace("plant_substeps: 10", "plant_substeps: 1")'
variant silence paper-case1 's += "faults:\n  silence_at_s: 1.5\n  silence_for_s: 0.1\n"'
variant reboot paper-case1 's += "faults:\n  reboot_drive: 0\n  reboot_at_s: 1\n"'
variant glitch paper-case1 's += "faults:\n  glitch_encoder: 0\n  glitch_at_s: 1.5\n  glitch_frames: 3\n"'
variant malformed paper-case1 's += "faults:\n  malformed_at_s: 1.5\n"'
variant drop paper-case1 'extra = "  bus_drop_probability: 0.02\n  seed: 7\n"; '"$hw"
variant latency paper-case1 'extra = "  bus_latency_us: 400\n"; '"$hw"
# Real time in a guest: 100 Hz (a guest's scheduling cannot hold 1 kHz), plant substeps scaled
# to keep the 0.1 ms RK4 step, feedback stale after 0.2 s and heartbeats lost after 0.5 s; an
# overrun never stops the loop and boot may take up to 60 s (a busy emulated machine).
# The silence run also arms the drives' 0.1 s command watchdog: the controller's parting idle
# frames fall into the silence, and the drives must stop by themselves.
rt_wd='extra = "  watchdog_timeout_us: 100000\n"; '"$hw"
if [ "${FJ_IN_UML:-0}" = 1 ]; then
  rt100='s = s.replace("period_s: 0.001", "period_s: 0.01").replace("plant_substeps: 10", "plant_substeps: 100"); extra = "  estimator_bandwidth_rad_s: 50\n  stale_after_s: 0.2\n  heartbeat_timeout_s: 0.5\n"; '"$hw"
  variant rt paper-case1 "$rt100"
  variant rt-silence paper-case1 "$rt100; $rt_wd"
  rt_extra=(--controller-option=--max-missed-ticks=100000 --controller-option=--boot-timeout=60)
else
  variant rt paper-case1 ''
  variant rt-silence paper-case1 "$rt_wd"
  rt_extra=()
fi

make_variants || { echo "hil_runs: writing the scenario variants failed"; exit 1; }

status=0
# hil NAME SCENARIO [fj-hil options...]
hil() {
  local name=$1 sc=$2; shift 2
  local d=$out/$name
  local t0; t0=$(date +%s.%N)
  "$bin/fj-hil" --scenario "$out/scenarios/$sc.yaml" --out "$d" "$@" > "$out/$name.log" 2>&1
  local rc=$?
  echo "$rc" > "$d.rc"
  printf '%s: fj-hil exit %d (%.1f s wall)\n' "$name" "$rc" "$(echo "$(date +%s.%N) - $t0" | bc)"
  if [ ! -s "$d/summary.json" ]; then
    echo "$name: FAILED, no summary.json ($(head -c 400 "$out/$name.log"))"
    status=1
  fi
}

hil lockstep/case1 case1 --duration 6
hil lockstep/case2 case2 --duration 6
hil lockstep/case1-2s-a case1 --duration 2
hil lockstep/cia402 cia402 --duration 2
hil lockstep/cia402-stored cia402-stored --duration 0.3
hil lockstep/iiwa14-cia402 iiwa14-cia402 --duration 0.3
hil lockstep/streamed streamed --duration 2
hil lockstep/canfd canfd --duration 2
hil lockstep/case1-2s-b case1 --duration 2
hil lockstep/iiwa14-tf iiwa14-tf --duration 1
hil lockstep/iiwa14-ap-4bus iiwa14-ap-4bus --duration 1
hil lockstep/iiwa14-predict iiwa14-predict --duration 0.5
hil lockstep/case2-ap case2-ap --duration 3
hil lockstep/case1-10khz case1-10khz --duration 0.5
for f in silence reboot glitch malformed drop latency; do hil "lockstep/$f" "$f" --duration 2; done
hil lockstep/sigint case1 --duration 30 --interrupt-after-ticks 1500
# A peer that dies mid-run (exit 9 after tick 600, no parting word): the survivor must give up
# within --lockstep-timeout with exit 3 and say why; fj-hil exits 1.
hil lockstep/dead-plant case1 --duration 5 --plant-option=--crash-after-ticks=600
hil lockstep/dead-controller case1 --duration 5 --controller-option=--crash-after-ticks=600
# The lockstep soak at a small size (tools/bench/hil_soak.sh --phase run; hil_soak checks it):
# random faults every 0.4-0.6 s and the operator that resumes and recovers, 3 s.
"$(dirname "$0")/../../tools/bench/hil_soak.sh" --phase run --bin "$bin" --out "$out/soak" --duration 3 \
    --interval 0.4,0.6 --seed 5 || status=1
[ -s "$out/soak/hil/summary.json" ] || { echo "soak: FAILED, no summary.json"; status=1; }
hil realtime/clean rt --mode realtime --duration 5 "${rt_extra[@]}"
# The silence ends the run (--exit-on-stop), however far the plant's time lags the wall clock.
hil realtime/silence rt-silence --mode realtime --duration 60 --controller-option=--exit-on-stop \
    --plant-option=--silence-at=1 --plant-option=--silence-for=3 "${rt_extra[@]}"
if [ $# -gt 0 ]; then
  "$@" > "$out/extra.log" 2>&1 < /dev/null
  rc=$?
  echo "extra: $* exit $rc"
  [ $rc = 0 ] || echo "extra: exit $rc ($(head -c 400 "$out/extra.log"))"
fi
exit $status
