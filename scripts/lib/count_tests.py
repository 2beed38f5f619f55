#!/usr/bin/env python3
"""Counts the test cases of one ctest run, case by case (used by scripts/test).

  count_tests.py STEP BUILD_DIR CTEST_JUNIT

BUILD_DIR is the folder ctest ran in; CTEST_JUNIT the file its --output-junit
wrote (one entry per ctest test). Each ctest test's own cases are read from the
JUnit XML its command writes: the file named by GTEST_OUTPUT=xml:FILE in its
ENVIRONMENT (the core's gtests, libvisualloc/CMakeLists.txt) or the .xml file
given on its command line (catkin's gtests and rostests, written by catkin's
run_tests.py). A test without such a file (a shell test) counts as one case.

A case counts as failed if its XML says <failure> or <error>; skipped (with the
reason printed) if it says <skipped>. A ctest test that failed (crash, timeout,
non-zero exit) without a failed case in a fresh XML counts as one more failed
case, so no failure is hidden by an XML written before the crash or missing.
A ctest test whose results file is older than this run's start is not read.

Prints the failed and skipped cases, then "STEP: N passed, N failed, N skipped
(M ctest tests)" and as last line "COUNTS passed failed skipped" for the
caller. Exits 0, or 2 when CTEST_JUNIT is missing or unreadable (ctest did not
run): the caller treats that as a step that did not run.
"""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET


def results_file(test):
    """The JUnit XML a ctest test's command writes, or None."""
    for prop in test.get("properties", []):
        if prop.get("name") == "ENVIRONMENT":
            for v in prop.get("value", []):
                if v.startswith("GTEST_OUTPUT=xml:"):
                    return v[len("GTEST_OUTPUT=xml:"):]
    for arg in test.get("command", []):
        if arg.endswith(".xml") and "test_results" in arg:
            return arg
    return None


def read_cases(path):
    """[(case name, 'passed'|'failed'|'skipped', reason)] from a JUnit XML file."""
    cases = []
    root = ET.parse(path).getroot()
    for tc in root.iter("testcase"):
        name = "%s.%s" % (tc.get("classname", ""), tc.get("name", ""))
        if tc.get("status") == "notrun":            # gtest DISABLED_ cases
            cases.append((name, "skipped", "disabled (DISABLED_ prefix)"))
            continue
        bad = tc.find("failure")
        if bad is None:
            bad = tc.find("error")
        skip = tc.find("skipped")
        if bad is not None:
            msg = bad.get("message") or (bad.text or "")
            # gtest: "file:line\n<what failed>": both, on one line.
            lines = [l.strip() for l in msg.strip().splitlines() if l.strip()]
            cases.append((name, "failed", ": ".join(lines[:2])))
        elif skip is not None or tc.get("result") == "skipped":
            msg = ""
            if skip is not None:
                msg = skip.get("message") or (skip.text or "")
            # gtest puts "file:line\n<reason>" in the message: keep the reason.
            lines = [l.strip() for l in msg.strip().splitlines() if l.strip()]
            reason = lines[-1] if lines else "no reason given"
            cases.append((name, "skipped", reason))
        else:
            cases.append((name, "passed", ""))
    return cases


def main():
    if len(sys.argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    step, build, junit = sys.argv[1:]
    try:
        entries = ET.parse(junit).getroot().findall("testcase")
        start = os.path.getmtime(junit) - float(ET.parse(junit).getroot().get("time", "0")) - 5
    except (OSError, ET.ParseError) as e:
        print("%s: no ctest results (%s)" % (step, e))
        print("COUNTS 0 0 0")
        return 2
    shown = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"],
                           capture_output=True, text=True, check=False).stdout
    tests = {t["name"]: t for t in json.loads(shown or '{"tests": []}').get("tests", [])}

    counts = {"passed": 0, "failed": 0, "skipped": 0}
    lines = []
    for e in entries:
        name = e.get("name")
        ctest_status = e.get("status")          # run | fail | disabled | notrun
        ctest_failed = ctest_status == "fail"
        path = results_file(tests.get(name, {}))
        cases = None
        if path and os.path.isfile(path) and os.path.getmtime(path) >= start:
            try:
                cases = read_cases(path)
            except ET.ParseError as err:
                lines.append("  FAILED %s: unreadable results %s (%s)" % (name, path, err))
                counts["failed"] += 1
                continue
        if cases is None:
            if ctest_failed:
                cases = [(name, "failed", "ctest: failed, no results file")]
            elif ctest_status in ("disabled", "notrun") or e.find("skipped") is not None:
                s = e.find("skipped")
                reason = s.get("message") if s is not None and s.get("message") else "skipped by ctest"
                cases = [(name, "skipped", reason)]
            else:
                cases = [(name, "passed", "")]
        elif ctest_failed and not any(c[1] == "failed" for c in cases):
            cases.append((name, "failed", "ctest: failed (crash, timeout or exit code) with no failed case in %s" % path))
        for case, result, reason in cases:
            counts[result] += 1
            if result == "failed":
                lines.append("  FAILED  %s  [%s] %s" % (case, name, reason))
            elif result == "skipped":
                lines.append("  skipped %s  [%s]: %s" % (case, name, reason))
    for l in lines:
        print(l)
    print("%s: %d passed, %d failed, %d skipped (%d ctest tests)" %
          (step, counts["passed"], counts["failed"], counts["skipped"], len(entries)))
    print("COUNTS %d %d %d" % (counts["passed"], counts["failed"], counts["skipped"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
