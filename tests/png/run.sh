#!/usr/bin/env bash
# Runs a test script of this folder with python3, or skips (77) without it.
if ! command -v python3 >/dev/null 2>&1; then
  echo "SKIP: python3 is not installed; the PNG/PPM independence and hostile-input tests need it"
  exit 77
fi
exec python3 -B "$@"  # -B: no __pycache__ left in the source tree
