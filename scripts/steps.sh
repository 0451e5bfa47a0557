# Sourced by scripts/test.sh, scripts/python_check.sh and tools/oracle/shared_checks.sh: the
# cargo target folder, the one virtual environment every Python tool of the tests lives in,
# and steps that run on after a failure and are listed at the end.

# The cargo target folder (CARGO_TARGET_DIR or the workspace's target/).
target_dir() {
  cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])'
}

# ensure_venv: one virtual environment under the target folder holds every Python tool the
# tests use (Pinocchio as the oracle, never a dependency of the product; pytest, maturin,
# Ray, pyarrow, matplotlib). Nothing is installed into a system interpreter: Debian's
# python3 is externally managed (PEP 668) and refuses it. Sets PY to the venv's python.
# The packages are installed again only when tools/python-test-requirements.txt changed.
ensure_venv() {
  local target venv req stamp
  target="$(target_dir)"
  venv="$target/python-venv"
  req="tools/python-test-requirements.txt"
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import sys" >/dev/null 2>&1; then
    rm -rf "$venv"
    if ! python3 -m venv "$venv" >/dev/null 2>&1; then
      # Debian's python3 has venv's ensurepip in a package of its own.
      echo "== installing python3-venv (Debian: venv needs it)"
      local sudo=""
      [ "$(id -u)" -eq 0 ] || sudo="sudo"
      $sudo apt-get update -qq
      DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
      rm -rf "$venv"
      python3 -m venv "$venv"
    fi
  fi
  PY="$venv/bin/python"
  stamp="$venv/.requirements.sha256"
  if [ "$(sha256sum <"$req")" != "$(cat "$stamp" 2>/dev/null)" ]; then
    echo "== installing the tests' Python tools into $venv ($(tr '\n' ' ' <"$req"))"
    "$PY" -m pip install --quiet --disable-pip-version-check --upgrade pip
    "$PY" -m pip install --quiet --disable-pip-version-check -r "$req"
    sha256sum <"$req" >"$stamp"
  fi
  export PY
}

# cpu_seconds: the CPU time (user + system) this shell and its waited-for children used, s
# (from /proc, which a command substitution's subshell can read for its parent via $$).
cpu_seconds() {
  awk -v hz="$(getconf CLK_TCK)" '{ sub(/.*\) /, ""); print ($12 + $13 + $14 + $15) / hz }' "/proc/$$/stat"
}

failed=()
not_run=()
# step NAME COMMAND...: runs it and remembers a failure instead of stopping there. Exit
# status 77 (as in automake's test drivers) means the step could not run here: it is listed
# as not run, never counted as passed.
step() {
  local name="$1" status=0 start=$SECONDS cpu0
  shift
  echo "== $name"
  cpu0="$(cpu_seconds)"
  "$@" || status=$?
  echo "   ($((SECONDS - start)) s, CPU $(awk -v a="$cpu0" -v b="$(cpu_seconds)" 'BEGIN { printf "%.0f", b - a }') s)"
  case "$status" in
    0) ;;
    77) not_run+=("$name") ;;
    *) failed+=("$name") ;;
  esac
}

# finish SCRIPT: the steps not run, the failed ones, and exit 1 if any failed.
finish() {
  if [ ${#not_run[@]} -gt 0 ]; then
    echo "== $1: NOT RUN here (see each step's reason above):"
    printf '   %s\n' "${not_run[@]}"
  fi
  if [ ${#failed[@]} -gt 0 ]; then
    echo "== $1: FAILED:"
    printf '   %s\n' "${failed[@]}"
    exit 1
  fi
  echo "== $1: every step that ran passed"
}
