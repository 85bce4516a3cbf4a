#!/usr/bin/env bash
# Command-line tests: exit codes, JSON fields and error messages of the hwm executable.
# Usage: run_cli_tests.sh HWM SHARED_DIR [NAME]   (NAME: only cli_NAME.sh; ctest runs one test per script)
set -uo pipefail
HWM="$1"
SHARED="$2"
M="$SHARED/meshes"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }
check() { local name="$1"; shift; if "$@"; then ok "$name"; else bad "$name"; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); print(eval('d'+sys.argv[1]))" "$2"; }

for t in "$(dirname "$0")"/cli_${3:-*}.sh; do source "$t"; done

echo "$fails failure(s)"
[[ $fails -eq 0 ]]
