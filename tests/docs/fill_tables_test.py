#!/usr/bin/python3
"""tools/docs/fill_tables.py --check on copies of the docs: an unchanged copy passes, one number
changed in a generated table is reported with its doc, table and line (exit 1), a malformed or
missing results file is exit 2, and filling the changed copy restores the results' number.

    fill_tables_test.py REPO
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

REPO = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else ".")
TOOL = os.path.join(REPO, "tools", "docs", "fill_tables.py")


def check(root, results, *docs, fill=False):
    args = [sys.executable, TOOL, "--root", root, "--results", results] + ([] if fill else ["--check"])
    return subprocess.run(args + list(docs), capture_output=True, text=True)


class FillTables(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        self.results = os.path.join(REPO, "docs", "results")
        os.makedirs(os.path.join(self.tmp, "docs"))

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def copy(self, doc):
        dst = os.path.join(self.tmp, doc)
        shutil.copyfile(os.path.join(REPO, doc), dst)
        return dst

    def test_the_unchanged_docs_pass(self):
        docs = [self.copy(d) for d in ("docs/drives.md", "docs/delay.md", "docs/benchmarks.md")]
        p = check(self.tmp, self.results, *docs)
        self.assertEqual(p.returncode, 0, p.stderr)

    def test_one_changed_number_is_reported_with_doc_table_and_line(self):
        doc = self.copy("docs/delay.md")
        lines = open(doc).read().split("\n")
        begin = next(i for i, l in enumerate(lines) if l.startswith("<!-- table:delay-paper-cia402 begin"))
        row = begin + 3  # header, rule, first row
        self.assertIn("3.74e-2", lines[row])
        lines[row] = lines[row].replace("3.74e-2", "3.75e-2", 1)
        open(doc, "w").write("\n".join(lines))
        p = check(self.tmp, self.results, doc)
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        self.assertIn(f"docs/delay.md:{row + 1}: table delay-paper-cia402 differs", p.stderr)
        self.assertIn("3.75e-2", p.stderr)
        self.assertEqual(check(self.tmp, self.results, doc, fill=True).returncode, 0)
        self.assertEqual(open(doc).read(), open(os.path.join(REPO, "docs/delay.md")).read())

    def test_a_changed_line_of_a_verbatim_table_is_reported(self):
        doc = self.copy("docs/benchmarks.md")
        text = open(doc).read()
        self.assertIn("| 2575 |", text)
        open(doc, "w").write(text.replace("| 2575 |", "| 2576 |", 1))
        p = check(self.tmp, self.results, doc)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("table bench-results differs", p.stderr)

    def test_a_malformed_results_file_is_exit_2(self):
        results = os.path.join(self.tmp, "results")
        shutil.copytree(self.results, results)
        with open(os.path.join(results, "delay.json"), "w") as f:
            f.write("{not json")
        p = check(self.tmp, results, self.copy("docs/delay.md"))
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("delay.json", p.stderr)

    def test_a_row_with_a_cell_missing_is_exit_2(self):
        results = os.path.join(self.tmp, "results")
        shutil.copytree(self.results, results)
        path = os.path.join(results, "drives.json")
        data = json.load(open(path))
        data["tables"]["drives-measured"]["rows"][0].pop()
        json.dump(data, open(path, "w"))
        p = check(self.tmp, results, self.copy("docs/drives.md"))
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("table drives-measured: row 1 has 2 cells for 3 columns", p.stderr)

    def test_a_nan_or_a_bad_format_is_exit_2_naming_the_row(self):
        for change, message in ((lambda t: t["rows"][0].__setitem__(1, float("nan")), "not finite"),
                                (lambda t: t["columns"][1].__setitem__("format", "{:d} rad"), "format")):
            results = os.path.join(self.tmp, "results")
            shutil.rmtree(results, ignore_errors=True)
            shutil.copytree(self.results, results)
            path = os.path.join(results, "drives.json")
            data = json.load(open(path))
            change(data["tables"]["drives-measured"])
            json.dump(data, open(path, "w"))
            p = check(self.tmp, results, self.copy("docs/drives.md"))
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("table drives-measured: row 1", p.stderr)
            self.assertIn(message, p.stderr)

    def test_a_marked_table_without_results_is_exit_2(self):
        doc = os.path.join(self.tmp, "docs", "x.md")
        open(doc, "w").write("<!-- table:nowhere begin -->\n| a |\n<!-- table:nowhere end -->\n")
        p = check(self.tmp, self.results, doc)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("table nowhere: no results file", p.stderr)


if __name__ == "__main__":
    unittest.main()
