#!/usr/bin/python3
"""Runs one rostest case for ctest, so that a failing case fails ctest and is
counted by scripts/test_summary.py.

    run_rostest.py CASE.test RESULTS_DIR

rostest starts its own master on a free port (never 11311), runs the case's
test programs and writes their JUnit XML under a results tree of its own,
which is kept in RESULTS_DIR/rostest/CASE/ (outside the *.xml glob of
test_summary.py, so nothing is counted twice). Each test program's XML is
copied to RESULTS_DIR/CASE.xml (CASE-<test>.xml if the case has several).
catkin's add_rostest + run_tests would exit 0 on failure; here the exit
status is rostest's (0 only when every test passed). When rostest fails
without a failing test case in the copied XML (a test timed out, crashed,
wrote no results, or a node failed to launch), RESULTS_DIR/CASE.xml records
that as a failed test case, with the end of rostest's output.
"""
import glob
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from xml.sax.saxutils import escape, quoteattr


def failures(path):
    """(failed test cases, test cases) in a JUnit XML file; unreadable = 1 failure."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return 1, 0
    cases = list(root.iter("testcase"))
    failed = [c for c in cases if c.find("failure") is not None or c.find("error") is not None]
    for c in failed:
        for f in list(c.iter("failure")) + list(c.iter("error")):
            print("FAILED %s.%s: %s" % (c.get("classname"), c.get("name"),
                                         (f.get("message") or f.text or "").strip()))
    return len(failed), len(cases)


def main():
    test_file, results_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    case = os.path.splitext(os.path.basename(test_file))[0]
    raw = os.path.join(results_dir, "rostest", case)
    shutil.rmtree(raw, ignore_errors=True)
    for old in glob.glob(os.path.join(results_dir, case + ".xml")) + \
            glob.glob(os.path.join(results_dir, case + "-*.xml")):
        os.remove(old)

    p = subprocess.run(["rostest", "--results-base-dir", raw, test_file],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    sys.stdout.write(p.stdout)

    # the test programs' own results (rostest's summary is rostest-*.xml)
    results = sorted(glob.glob(os.path.join(raw, "*", "rosunit-*.xml")))
    failed = 0
    for path in results:
        name = os.path.basename(path)[len("rosunit-"):-len(".xml")]
        out = case if len(results) == 1 else case + "-" + name
        shutil.copyfile(path, os.path.join(results_dir, out + ".xml"))
        n_failed, n_cases = failures(path)
        failed += n_failed + (n_cases == 0)
    if (p.returncode != 0 or not results) and failed == 0:
        why = "rostest exit status %d, %d result file(s)" % (p.returncode, len(results))
        print("FAILED %s: %s" % (case, why))
        tail = "\n".join(p.stdout.splitlines()[-60:])
        with open(os.path.join(results_dir, case + ".xml"), "w") as f:
            f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
                    '<testsuite name=%s tests="1" failures="1" errors="0">\n'
                    '  <testcase classname="rostest" name=%s>\n'
                    '    <failure message=%s>%s</failure>\n'
                    '  </testcase>\n</testsuite>\n'
                    % (quoteattr(case), quoteattr(case), quoteattr(why), escape(tail)))
    return 0 if p.returncode == 0 and results and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
