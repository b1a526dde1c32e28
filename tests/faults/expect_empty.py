#!/usr/bin/env python3
"""Fails (exit 1, printing it) if FILE is not empty, or is missing: for a finding that a test
records for a check of its own (faults:*-bitwise, faults:io-error-after-rename), so that the test
that found it still says whether the rest held.

Usage: expect_empty.py FILE WHAT
"""
import sys

if len(sys.argv) != 3:
    print(__doc__, file=sys.stderr)
    sys.exit(2)
try:
    text = open(sys.argv[1], encoding="utf-8").read()
except OSError as e:
    print(f"FAIL: {sys.argv[2]}: {sys.argv[1]} was not written ({e}): did its test run?", file=sys.stderr)
    sys.exit(1)
if text.strip():
    print(f"FAIL: {sys.argv[2]}:\n{text}", file=sys.stderr)
    sys.exit(1)
print(f"-- {sys.argv[2]}: holds")
