# Sourced by scripts/test.sh and tools/oracle/shared_checks.sh: the Pinocchio oracle's
# install, and steps that run on after a failure and are listed at the end.

# Pinocchio, a test oracle only (never a dependency of the product).
ensure_pinocchio() {
  if ! python3 -c "import pinocchio" >/dev/null 2>&1; then
    echo "== installing Pinocchio (test oracle only)"
    python3 -m pip install --quiet pin
  fi
}

failed=()
# step NAME COMMAND...: runs it and remembers a failure instead of stopping there.
step() {
  local name="$1"
  shift
  echo "== $name"
  "$@" || failed+=("$name")
}

# finish SCRIPT: the failed steps, and exit 1 if there were any.
finish() {
  if [ ${#failed[@]} -gt 0 ]; then
    echo "== $1: FAILED:"
    printf '   %s\n' "${failed[@]}"
    exit 1
  fi
  echo "== $1: every step passed"
}
