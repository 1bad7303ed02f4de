#!/usr/bin/python3
"""Judges one ctest run by its JUnit report (ctest --output-junit): make test's skip gate.

  skip_report.py --junit FILE --allowlist FILE --summary PREFIX [--ctest-exit N] [--ci]

A skip is any of:
  - a ctest test that did not run for a reason of its own: SKIP_RETURN_CODE, a matched
    SKIP_REGULAR_EXPRESSION (gtest_discover_tests sets one for GTEST_SKIP) or DISABLED;
  - a GoogleTest case that printed "[  SKIPPED ] Suite.Case" inside a ctest test that passed
    (a gtest binary registered as one ctest test, or run through a script), and the DISABLED_
    cases such a run reports ("YOU HAVE 2 DISABLED TESTS"), counted as one skip of that test.
A skip is allowed when its ctest name or its gtest Suite.Case is an entry of the allow-list
(`NAME  # reason`, one a line; '#' lines and blank lines are comments; an entry without a
reason is an error), or when it is a ctest skip whose every skipped gtest case is allowed.
With --ci (make test under CI=true, where toolchain/setup.sh has installed everything) the
allow-list is not read and no skip is allowed.

Prints every skip with its reason and verdict, then, as the last line,
  PREFIX, T tests, F failed, S skipped (A allowed)[; ...what made it fail]
Exit 0 when ctest exited 0 and every skip is allowed; 1 otherwise (also when the report is
missing or unreadable, or the allow-list is malformed).
"""
import argparse
import re
import sys
import xml.etree.ElementTree as ET

# ctest's <skipped message> for a test that skipped itself; any other "notrun" (no executable,
# a failed fixture) is a failure, which ctest reports in its exit status.
SKIP_MESSAGES = ("SKIP_RETURN_CODE", "SKIP_REGULAR_EXPRESSION_MATCHED")
# gtest's per-case line "[  SKIPPED ] Suite.Case (0 ms)" and its summary's "[  SKIPPED ] Suite.Case";
# not the summary's header "[  SKIPPED ] 2 tests, listed below:".
GTEST_SKIPPED = re.compile(r"^\[  SKIPPED \] ([A-Za-z_][\w/]*\.[\w/]+)(?: \(\d+ ms\))?\s*$")
GTEST_DISABLED = re.compile(r"^\s*YOU HAVE (\d+) DISABLED TESTS?\s*$", re.MULTILINE)
ENTRY = re.compile(r"^(\S+)\s+#\s*(\S.*)$")


def read_allowlist(path):
    """{name: reason}; raises ValueError on an entry without a reason."""
    allowed = {}
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            m = ENTRY.match(line)
            if not m:
                raise ValueError(f"{path}:{n}: want `NAME  # reason`, got {line!r}")
            allowed[m.group(1)] = m.group(2).strip()
    return allowed


def gtest_skips(output):
    """{Suite.Case: its skip message} of the gtest cases that output reports as skipped, in order."""
    skips, current, why = {}, None, {}
    lines = output.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("[ RUN      ] "):
            current = line[13:].strip()
        elif line.rstrip().endswith(": Skipped") and current and i + 1 < len(lines):
            why[current] = lines[i + 1].strip()  # gtest: "file:line: Skipped", then the message
        m = GTEST_SKIPPED.match(line)
        if m and m.group(1) not in skips:
            skips[m.group(1)] = why.get(m.group(1), "")
    return skips


def reason_in(output):
    """The first line of output that says why it skipped, for the report."""
    for line in output.splitlines():
        if "SKIPPED:" in line:
            return line[line.index("SKIPPED:") + 8:].strip()
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--junit", required=True)
    ap.add_argument("--allowlist", required=True)
    ap.add_argument("--summary", required=True, help="start of the summary line")
    ap.add_argument("--ctest-exit", type=int, default=0)
    ap.add_argument("--ci", action="store_true", help="allow no skip; ignore the allow-list")
    a = ap.parse_args()

    problems = []
    if a.ctest_exit != 0:
        problems.append(f"ctest exit {a.ctest_exit}")
    allowed = {}
    if not a.ci:
        try:
            allowed = read_allowlist(a.allowlist)
        except (OSError, ValueError) as e:
            problems.append(f"allow-list: {e}")
    try:
        cases = ET.parse(a.junit).getroot().iter("testcase")
        cases = list(cases)
    except (OSError, ET.ParseError) as e:
        print(f"{a.summary}, no test report ({e}); ctest exit {a.ctest_exit}")
        return 1

    n_failed = 0
    skips = []  # (name shown, allowed reason or None, why it skipped)
    for case in cases:
        name, status = case.get("name"), case.get("status")
        output = case.findtext("system-out") or ""
        skipped = case.find("skipped")
        inner = gtest_skips(output)
        if status == "fail" or (status == "notrun" and not (
                skipped is not None and skipped.get("message", "").startswith(SKIP_MESSAGES))):
            n_failed += 1
            continue
        if status in ("notrun", "disabled"):
            why = "DISABLED" if status == "disabled" else (
                "; ".join(r for r in inner.values() if r) or reason_in(output) or skipped.get("message"))
            ok = allowed.get(name)
            if ok is None and inner and all(c in allowed for c in inner):
                ok = "; ".join(f"{c}: {allowed[c]}" for c in inner)
            label = name if not inner or list(inner) == [name] else f"{name} (gtest {', '.join(inner)})"
            skips.append((label, ok, why))
        else:  # passed, with gtest cases skipped or disabled inside
            for c, why in inner.items():
                skips.append((f"{c} (gtest, inside passing test {name})", allowed.get(c),
                              why or "GTEST_SKIP"))
            disabled = GTEST_DISABLED.search(output)
            if disabled:
                skips.append((f"{name} ({disabled.group(1)} DISABLED_ gtest cases inside)",
                              allowed.get(name), "DISABLED_ prefix"))

    n_allowed = 0
    for label, ok, why in skips:
        if ok is None:
            verdict = "NOT ALLOWED (CI=true: nothing may skip)" if a.ci else \
                "NOT ALLOWED (not in tests/skip_allowlist.txt)"
        else:
            n_allowed += 1
            verdict = f"allowed: {ok}"
        print(f"SKIP {label}: {why or 'no reason printed'} -- {verdict}")
    if len(skips) > n_allowed:
        problems.append(f"{len(skips) - n_allowed} skipped without leave")
    line = f"{a.summary}, {len(cases)} tests, {n_failed} failed, {len(skips)} skipped ({n_allowed} allowed)"
    print(line + "".join(f"; {p}" for p in problems))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
