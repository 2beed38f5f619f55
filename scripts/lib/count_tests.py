#!/usr/bin/env python3
"""Counts the test cases of one ctest run, case by case (used by scripts/test).

  count_tests.py STEP BUILD_DIR CTEST_JUNIT

BUILD_DIR is the folder ctest ran in; CTEST_JUNIT the file its --output-junit
wrote (one entry per ctest test). Each ctest test's own cases are read from the
JUnit XML its command writes: the file named by GTEST_OUTPUT=xml:FILE in its
ENVIRONMENT (the core's gtests, libvisualloc/CMakeLists.txt) or the .xml file
given on its command line (catkin's gtests and rostests, written by catkin's
run_tests.py; for a rostest, the rosunit-<test-name>.xml of each <test> node
of its launch file). A test without such a file (a shell test) counts as one case.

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


def rostest_parts(test, results):
    """The gtest results of a rostest's test nodes: rosunit-<test-name>.xml
    beside its rostest-*.xml, one per <test> of its launch file (rostest's own
    file holds one case per launch file, not the cases of the test nodes)."""
    launch = next((a for a in test.get("command", []) if a.endswith(".test")), None)
    if launch is None:
        for arg in test.get("command", []):      # the rostest command is one string
            for word in arg.split():
                if word.endswith(".test"):
                    launch = word
    if launch is None or not os.path.isfile(launch):
        return []
    try:
        names = [t.get("test-name") for t in ET.parse(launch).getroot().iter("test")]
    except ET.ParseError:
        return []
    folder = os.path.dirname(results)
    return [os.path.join(folder, "rosunit-%s.xml" % n) for n in names if n]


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
        if cases is not None and path and os.path.basename(path).startswith("rostest-"):
            # Each test node's cases (from its gtest XML) instead of the
            # launch file's one case; the launch file's failure (a node died,
            # time-limit) stays if no case of a test node says it.
            parts = []
            for part in rostest_parts(tests.get(name, {}), path):
                if os.path.isfile(part) and os.path.getmtime(part) >= start:
                    parts += read_cases(part)
                else:
                    parts.append((os.path.basename(part), "failed", "no results: the test node did not run"))
            if parts:
                launch_failures = [c for c in cases if c[1] == "failed"]
                cases = parts + ([] if any(c[1] == "failed" for c in parts) else launch_failures)
        if cases is not None and ctest_failed and not any(c[1] == "failed" for c in cases):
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
