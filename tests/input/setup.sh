# Sourced by the input tests: RAYCAST and WORKDIR from the command line, a
# fresh WORKDIR removed on exit, and `fail` to record a failure in $status.
set -u
raycast=$1
work=$2
rm -rf "$work" && mkdir -p "$work"
trap 'rm -rf "$work"' EXIT
status=0
fail() { echo "FAILED: $*"; status=1; }
