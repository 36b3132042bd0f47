#!/usr/bin/env python3
"""Counts test cases in the JUnit XML files the test runs wrote and prints
"N passed, M failed" as the last line. Exit status 1 if any failed or if no
test ran at all."""
import glob
import sys
import xml.etree.ElementTree as ET

passed = failed = 0
for d in sys.argv[1:]:
    for path in sorted(glob.glob(d + "/*.xml")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            print(f"{path}: unreadable test results: {e}")
            failed += 1
            continue
        for case in root.iter("testcase"):
            if case.get("status") == "notrun" or case.find("skipped") is not None:
                continue
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                print(f"FAILED: {path}: {case.get('classname')}.{case.get('name')}")
            else:
                passed += 1
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed or passed == 0 else 0)
