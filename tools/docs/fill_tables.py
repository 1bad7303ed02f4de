#!/usr/bin/python3
"""Fills the measured tables of the docs from the results files under docs/results/.

    tools/docs/fill_tables.py            # rewrite every marked table from its results file
    tools/docs/fill_tables.py --check    # exit 1 naming the doc, table and first differing line

A doc marks a table with

    <!-- table:NAME begin (docs/results/FILE.json) -->
    ...
    <!-- table:NAME end -->

and exactly one results file defines NAME. A results file is JSON:

    {"command": "the command that wrote this file",
     "source": "what run output its numbers are",
     "tables": {"NAME": {"doc": "docs/X.md",
                         "columns": [{"header": "link 1", "format": "{:.6g} rad"}, ...],
                         "rows": [["label", 0.0374484, ...], ...]}}}

A cell is a number (formatted by its column's "format"), a string (verbatim), null ("—"), a list
of cells (each formatted as above, then joined by the column's "join", default " / ", or put into its
"template", e.g. "{0} ({1})") or
{"value": ..., "format": ..., "template": ..., "join": ...} (its own format and, for a list,
template or join). A column or cell with "minus": "−" prints
a negative number's sign as that character. Formats are Python format specs, plus
"{:.Ne}" (and a "{:.Ng}" that prints an exponent) printed with the exponent's sign and digits only (1.2e-6, not 1.2e-06), as the docs
write them, and "sig3": 0, 3 significant digits, or no decimals from 100 on (the comparison's
numbers). A table of kind "verbatim" is {"doc": ..., "kind": "verbatim", "file": PATH}: the
region is that file's text (docs/benchmarks.md's `make bench` results).

Exit status: 0 filled or equal, 1 a table differs (--check), 2 bad input (malformed results
file, unknown table, missing markers).
"""
import argparse
import glob
import json
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BEGIN = re.compile(r"^<!-- table:([A-Za-z0-9_.-]+) begin\b.*-->\s*$")
END = "<!-- table:{} end -->"
EXP = re.compile(r"e([+-])0*(\d)")


class BadInput(Exception):
    pass


def fmt_number(value, spec):
    if value is None:
        return "—"
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise BadInput(f"{value!r} is not a number (format {spec!r})")
    if not math.isfinite(value):
        raise BadInput(f"{value!r} is not finite (a failed run? write null for a missing value)")
    if spec == "sig3":  # tools/comparison/make_comparison.py's numbers
        return "0" if value == 0 else f"{value:.0f}" if abs(value) >= 100 else f"{value:.3g}"
    try:
        text = spec.format(value)
    except (ValueError, IndexError, KeyError) as e:
        raise BadInput(f"format {spec!r} of {value!r}: {e}")
    if re.search(r"\{:[^}]*[eg]\}", spec):  # also a g format that printed an exponent
        text = EXP.sub(lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), text)
    return text


def cell(value, column):
    spec = column.get("format", "{}")
    if value is None:
        return "—"
    if isinstance(value, str):
        return value
    if isinstance(value, dict):
        if "value" not in value:
            raise BadInput(f"cell {value!r} has no 'value'")
        inner = dict(column, format=value.get("format", spec))
        for key in ("template", "join"):
            if key in value:
                inner[key] = value[key]
        if "minus" in value:
            inner["minus"] = value["minus"]
        return cell(value["value"], inner)
    if isinstance(value, list):
        parts = [cell(v, {"format": spec, **({"minus": column["minus"]} if "minus" in column else {})})
                 for v in value]
        if "template" in column:
            try:
                return column["template"].format(*parts)
            except (ValueError, IndexError, KeyError) as e:
                raise BadInput(f"template {column['template']!r} of {parts}: {e}")
        return column.get("join", " / ").join(parts)
    text = fmt_number(value, spec)
    if column.get("minus") and text.startswith("-"):  # the doc's minus sign, e.g. "−"
        text = column["minus"] + text[1:]
    return text


def render(name, table):
    """The table's lines as the doc shows them."""
    if table.get("kind") == "verbatim":
        try:
            with open(os.path.join(ROOT, table["file"])) as f:
                return f.read().rstrip("\n").split("\n")
        except (OSError, KeyError, TypeError) as e:
            raise BadInput(f"table {name}: verbatim file: {e}")
    columns, rows = table.get("columns"), table.get("rows")
    if (not isinstance(columns, list) or not isinstance(rows, list) or not columns
            or not all(isinstance(c, dict) and isinstance(c.get("header"), str) for c in columns)):
        raise BadInput(f"table {name}: needs a list of columns, each with a header, and a list of rows")

    def line(cells):
        return "|" + "|".join(f" {c} " if c else " " for c in cells) + "|"

    lines = [line(c["header"] for c in columns), "|" + "|".join("---" for _ in columns) + "|"]
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != len(columns):
            raise BadInput(f"table {name}: row {i + 1} has {len(row) if isinstance(row, list) else 'no'}"
                           f" cells for {len(columns)} columns")
        try:
            lines.append(line(cell(v, c) for v, c in zip(row, columns)))
        except BadInput as e:
            raise BadInput(f"table {name}: row {i + 1}: {e}")
    return lines


def load_results(results_dir):
    """NAME -> (results file, table) over every results file."""
    tables = {}
    for path in sorted(glob.glob(os.path.join(results_dir, "**", "*.json"), recursive=True)):
        rel = os.path.relpath(path, ROOT)
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, ValueError) as e:
            raise BadInput(f"{rel}: {e}")
        if not isinstance(data, dict) or "tables" not in data:
            continue  # a run's own output kept beside the results (no tables in it)
        if not data.get("command"):
            raise BadInput(f"{rel}: no 'command' (the command that wrote it)")
        for name, table in data["tables"].items():
            if name in tables:
                raise BadInput(f"table {name}: defined in {tables[name][0]} and {rel}")
            if "doc" not in table:
                raise BadInput(f"{rel}: table {name} has no 'doc'")
            tables[name] = (rel, table)
    return tables


def regions(lines):
    """(name, first line index inside, end line index) of each marked region."""
    found = []
    i = 0
    while i < len(lines):
        m = BEGIN.match(lines[i])
        if m:
            name = m.group(1)
            end = END.format(name)
            j = i + 1
            while j < len(lines) and lines[j].strip() != end:
                j += 1
            if j == len(lines):
                raise BadInput(f"table {name}: no '{end}' after line {i + 1}")
            found.append((name, i + 1, j))
            i = j
        i += 1
    return found


def process(doc_path, doc_rel, tables, check, used):
    """Returns the messages of differing tables (check) or rewrites the doc."""
    text = open(doc_path).read()
    lines = text.split("\n")
    problems, out, last = [], [], 0
    for name, first, end in regions(lines):
        if name not in tables:
            raise BadInput(f"{doc_rel}: table {name}: no results file under docs/results/ defines it")
        rel, table = tables[name]
        if table["doc"] != doc_rel:
            raise BadInput(f"{doc_rel}: table {name}: {rel} gives it to {table['doc']}")
        used.add(name)
        want = render(name, table)
        have = lines[first:end]
        if have != want:
            k = next((k for k in range(max(len(have), len(want)))
                      if k >= len(have) or k >= len(want) or have[k] != want[k]))
            got = have[k] if k < len(have) else "(end of table)"
            exp = want[k] if k < len(want) else "(end of table)"
            problems.append(f"{doc_rel}:{first + k + 1}: table {name} differs from {rel}:\n"
                            f"  doc:     {got}\n  results: {exp}")
        out += lines[last:first] + want
        last = end
    out += lines[last:]
    if not check and problems:
        open(doc_path, "w").write("\n".join(out))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare only; exit 1 if a table differs")
    ap.add_argument("--results", default=os.path.join(ROOT, "docs", "results"),
                    help="the results directory (default docs/results)")
    ap.add_argument("--root", default=ROOT, help="where the docs' paths start (default the repository)")
    ap.add_argument("docs", nargs="*", help="docs to process (default README.md and docs/**/*.md)")
    a = ap.parse_args()
    try:
        tables = load_results(a.results)
        docs = a.docs or ([os.path.join(a.root, "README.md")]
                          + sorted(glob.glob(os.path.join(a.root, "docs", "**", "*.md"), recursive=True)))
        problems, used = [], set()
        for d in docs:
            rel = os.path.relpath(os.path.abspath(d), a.root)
            try:
                problems += process(d, rel, tables, a.check, used)
            except OSError as e:
                raise BadInput(f"{rel}: {e}")
        if not a.docs:
            missing = sorted(n for n in tables if n not in used)
            if missing:
                raise BadInput("no doc marks table(s) " + ", ".join(
                    f"{n} ({tables[n][0]} -> {tables[n][1]['doc']})" for n in missing))
    except BadInput as e:
        print(f"fill_tables: {e}", file=sys.stderr)
        return 2
    if a.check:
        for p in problems:
            print(p, file=sys.stderr)
        if problems:
            print(f"fill_tables: {len(problems)} table(s) differ from their results files; "
                  "rerun the run that wrote the results file, then tools/docs/fill_tables.py",
                  file=sys.stderr)
            return 1
        print(f"fill_tables: {len(used)} tables equal their results files")
        return 0
    print(f"fill_tables: {len(used)} tables, {len(problems)} rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
