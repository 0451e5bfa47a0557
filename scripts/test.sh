#!/usr/bin/env bash
# Runs every test of safetrack on a fresh Debian machine: installs what the tests need
# (a virtual display and Mesa's software OpenGL for the GUI tests, ffmpeg for the video
# test, Pinocchio as an independent oracle for the dynamics), then runs each step below
# even when an earlier one failed, and ends with the list of the failed steps (exit 1 if
# any). Reads nothing outside the repository; the checks against the reference Sawyer are
# tools/oracle/shared_checks.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v xvfb-run >/dev/null 2>&1 || need_apt+=(xvfb xauth)
# ffmpeg turns a recorded PNG sequence into an MP4 (crates/gui/tests/record_mp4.rs).
command -v ffmpeg >/dev/null 2>&1 || need_apt+=(ffmpeg)
for pkg in libgl1-mesa-dri libegl1 libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxi6; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "== installing ${need_apt[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
source "scripts/steps.sh"
ensure_venv


# A fresh clone has nothing beside it, so tracked files must not name the folder that CI
# and the developers have there (CI's own script and the docs may).
no_path_outside() {
  if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    echo "not a git checkout: skipped"
    return 0
  fi
  local hits
  hits="$(git grep -nE '\.\./shared' -- . ':(exclude).ci/' ':(exclude)*.md' || true)"
  if [ -n "$hits" ]; then
    echo "$hits"
    echo "these tracked files refer to a folder beside the repository"
    return 1
  fi
  echo "no tracked file outside .ci/ and *.md refers to a folder beside the repository"
}

crosscheck() {
  cargo build -q --workspace &&
    SAFETRACK_BIN="$(target_dir)/debug/safetrack" "$PY" tools/oracle/crosscheck.py
}

# The full tier: every test of the workspace, the ones the fast tier (plain `cargo test
# --workspace`) leaves out included (#[ignore]d with their reason: they open windows, or
# take minutes). A test that needs root is left out when this is not root, and listed as
# not run (exit 77 from this step after the others ran).
full_cargo_test() {
  local skip=() status=0
  if [ "$(id -u)" -ne 0 ]; then
    echo "   not root: the tests that need root (mount) are not run: ${ROOT_TESTS[*]}"
    for t in "${ROOT_TESTS[@]}"; do skip+=(--skip "$t"); done
  fi
  xvfb-run -a -s "-screen 0 1600x1000x24" \
    cargo test --workspace --no-fail-fast -- --include-ignored "${skip[@]}" || status=$?
  [ "$status" -ne 0 ] && return "$status"
  [ ${#skip[@]} -eq 0 ] || return 77
}
# The tests that need root: they say so in their #[ignore] reason.
ROOT_TESTS=(an_output_folder_that_is_a_mount_point_is_written)

step "no path outside the repository" no_path_outside
step "cross-check of 'safetrack dynamics' against Pinocchio (in-repo models)" crosscheck
step "a real one-node Slurm runs scripts/sweep.sbatch as a 4-task array; the merge equals a local sweep" scripts/slurm_check.sh
# In the dev profile: a smoke test needs no optimised build, and the dev artifacts are the
# ones the other steps already made (the bench profile would be a second full build).
step "benchmarks, run once each as smoke tests" cargo test --workspace --benches --no-fail-fast --profile dev
step "python package" scripts/python_check.sh
# Last, so that cargo test's own summary closes the test output.
step "cargo test, full tier (workspace, ignored tests included, under a virtual display)" \
  full_cargo_test

finish test.sh
