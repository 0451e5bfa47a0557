#!/usr/bin/env bash
# The Python package (python/): lints its Rust crate, builds and installs it with pip
# (maturin as the PEP 517 backend) into a virtual environment under the cargo target
# folder, with what its tests need (numpy, pytest, Pinocchio as the oracle, matplotlib,
# pyarrow, Ray for the sweep example), and runs its pytest suite. The crate is its own
# cargo workspace (a pyo3 extension module does not link as a test binary of the root
# one), so this script is where it is built, linted and tested.
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian's python3 has venv and pip in separate packages.
if ! python3 -c "import ensurepip, venv" >/dev/null 2>&1; then
  echo "== installing python3-venv"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3-venv python3-pip >/dev/null
fi

target="$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
venv="$target/python-venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet numpy pytest pin matplotlib pyarrow ray

echo "== clippy (python/)"
# In the root's target folder, with the root's dev profile (python/Cargo.toml): most
# dependencies are then the ones the root workspace's clippy already checked.
CARGO_TARGET_DIR="$target" cargo clippy --quiet --manifest-path python/Cargo.toml \
  --all-targets -- -D warnings

echo "== pip install ./python"
CARGO_TARGET_DIR="$target/python" "$py" -m pip install --quiet --force-reinstall --no-deps ./python

echo "== pytest (python/tests)"
# The tests compare with the CLI: the debug binary of the root workspace.
cargo build --quiet -p safetrack
SAFETRACK_BIN="$target/debug/safetrack" "$py" -m pytest -q python/tests "$@"
