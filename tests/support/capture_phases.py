"""The capture/check split shared by the bus tests that record a candump (tests/socketcan/
candump_decode_test.py and stream_test.py, tests/hil/cia402_candump_test.py).

--phase capture only captures, into the work directory (make test does it inside the one guest
boot of its tier: guest_batch.sh, hil_runs.sh); --phase check only checks what is there, on the
host; --phase all does both. A capture that cannot run here (exit 77) leaves a `skipped` file
with its reason, and the check phase then reports SKIPPED with that reason, so the verdict is
the same whichever phase sees it. Under CI=true, where toolchain/setup.sh has installed every
package, nothing may skip: either verdict is then a failure (exit 1).
"""
import os
import sys

SKIP = 77


def in_ci():
    return os.environ.get("CI") == "true"


def skip_status(reason):
    """Prints REASON as a skip and returns SKIP; under CI=true prints it as a failure, returns 1."""
    if in_ci():
        print(f"FAIL (CI=true: nothing may skip): {reason.removeprefix('SKIPPED: ')}")
        return 1
    print(reason)
    return SKIP


def add_phase_argument(parser):
    parser.add_argument("--phase", choices=("all", "capture", "check"), default="all")


def capture_phase(phase, workdir, stale, capture, proof, captured_message, missing_hint=""):
    """Runs PHASE's capture part. Returns an exit status to return at once, or None: go on and
    check. `stale`: the files of an earlier capture, removed first. `capture()` runs the capture
    and returns (exit status, its output, a failure message or None). `proof`: the file that
    exists once a capture succeeded."""
    skipped = os.path.join(workdir, "skipped")
    if phase != "check":
        for p in list(stale) + [skipped]:
            if os.path.exists(p):
                os.remove(p)
        status, output, failure = capture()
        if status == SKIP:
            with open(skipped, "w") as f:
                f.write(output)
            return skip_status(output.strip())
        sys.stdout.write(output)
        if status != 0:
            print(f"FAIL: {failure or f'capture exit {status}'}")
            return 1
        if phase == "capture":
            print(captured_message)
            return 0
    if os.path.exists(skipped):
        return skip_status(open(skipped).read().strip())
    if not os.path.exists(proof):
        print(f"FAIL: no capture in {workdir} (run --phase capture first{missing_hint})")
        return 1
    return None


def canmatrix_missing():
    """None when python3-can and python3-canmatrix import; else the SKIPPED line to print (the
    caller then exits 77). Under CI=true a missing package is a failure: prints why, exits 1."""
    import logging
    logging.getLogger("canmatrix").setLevel(logging.ERROR)  # its import-time format warnings
    try:
        import can  # noqa: F401
        import canmatrix  # noqa: F401
    except ImportError as e:
        why = f"SKIPPED: {e}; install python3-can and python3-canmatrix and use /usr/bin/python3"
        if in_ci():
            sys.exit(skip_status(why))
        return why
    return None
