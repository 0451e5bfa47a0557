#!/usr/bin/env bash
# The checks that need the reference Sawyer URDF, which is not in the repository (CI has it
# beside the checkout, a user's clone does not, so scripts/test.sh does without):
#
#   tools/oracle/shared_checks.sh [REFERENCE_URDF]    # default: $SAFETRACK_REFERENCE_SAWYER
#
# 1. The committed fixtures computed from the reference are what make_fixtures.py computes
#    from it now (and the in-repo models' fixtures too).
# 2. Live, against Pinocchio on the reference (head removed): `safetrack dynamics` loading the
#    reference, and loading builtin:sawyer.
# Runs every check, then lists the failed ones (exit 1 if any).
set -euo pipefail

ref="${1:-${SAFETRACK_REFERENCE_SAWYER:-}}"
if [ -z "$ref" ] || [ ! -f "$ref" ]; then
  echo "usage: $0 REFERENCE_URDF (or set SAFETRACK_REFERENCE_SAWYER); no file at '${ref}'" >&2
  exit 2
fi
ref="$(realpath "$ref")"
cd "$(dirname "$0")/../.."

source "scripts/steps.sh"

# On a cold machine the venv's install (downloads, mostly waiting) and the build (the CPU)
# take minutes each: they run side by side. The install's output is shown once it is done.
target="$(target_dir)"
bin="$target/debug/safetrack"
mkdir -p "$target"
venv_log="$target/shared-checks-venv.log"
(ensure_venv) >"$venv_log" 2>&1 &
venv_pid=$!
built=true
step "build safetrack (the venv's install beside it)" cargo build -q -p safetrack
[ ${#failed[@]} -eq 0 ] || built=false
venv_status=0
wait "$venv_pid" || venv_status=$?
cat "$venv_log"
if [ "$venv_status" -ne 0 ]; then
  echo "the tests' Python tools could not be installed (above)"
  exit 1
fi
ensure_venv # installed by now: sets PY

step "fixtures regenerated from $ref equal the committed ones" \
  "$PY" tools/oracle/make_fixtures.py --reference "$ref" --check

if $built; then
  step "cross-check of the reference Sawyer" \
    "$PY" tools/oracle/crosscheck.py --bin "$bin" --urdf "$ref" --remove-body head
  step "cross-check of builtin:sawyer against Pinocchio on the reference" \
    "$PY" tools/oracle/crosscheck.py --bin "$bin" --urdf builtin:sawyer --pin-urdf "$ref" \
    --remove-body head
else
  # An older binary may still be there: checking it would prove nothing.
  failed+=("build safetrack (so no cross-check ran)")
fi

finish shared_checks.sh
