#!/usr/bin/env bash
# The Python package (python/): lints its Rust crate, builds and installs it with pip
# (maturin as the PEP 517 backend, as a user's `pip install ./python` does) into the tests'
# virtual environment under the cargo target folder (scripts/steps.sh: ensure_venv), and
# runs its pytest suite, the documentation's Python blocks included. The crate is its own
# cargo workspace (a pyo3 extension module does not link as a test binary of the root
# one), so this script is where it is built, linted and tested.
#
# The wheel is built in the dev profile into the root's target folder: python/Cargo.toml
# has the root's dev profile, so the dependencies are the artifacts `cargo test` built,
# not a second release build of every crate (that is the user's `pip install`, a few
# minutes: README). SAFETRACK_WHEEL_PROFILE=release builds what a user gets.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/steps.sh
ensure_venv
target="$(target_dir)"
profile="${SAFETRACK_WHEEL_PROFILE:-dev}"

# The wheel's build must reuse the dependencies the root workspace compiled (the features
# of both builds alike: crates/workspace-hack); a drift only costs time, so it is said and
# the check goes on.
echo "== the wheel's build reuses the root workspace's dependencies"
"$PY" tools/feature_union.py || echo "   (the wheel will compile those crates again: see above)"

echo "== clippy (python/)"
CARGO_TARGET_DIR="$target" cargo clippy --quiet --manifest-path python/Cargo.toml \
  --all-targets -- -D warnings

echo "== pip install ./python (profile $profile)"
start=$SECONDS
if [ "$profile" = release ]; then
  CARGO_TARGET_DIR="$target/python" "$PY" -m pip install --quiet --disable-pip-version-check \
    --force-reinstall --no-deps ./python
else
  # A wheel for these tests only, so with the root workspace's rustflags (target-cpu=native,
  # .cargo/config.toml) instead of python/.cargo/config.toml's portable x86-64: RUSTFLAGS
  # replaces both, and with the flags, the features (crates/workspace-hack) and the versions
  # alike, the build reuses every dependency `cargo test` compiled.
  RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR="$target" MATURIN_PEP517_ARGS="--profile $profile" \
    "$PY" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
fi
echo "   built and installed in $((SECONDS - start)) s"

echo "== pytest (python/tests)"
# The tests compare with the CLI: the debug binary of the root workspace.
cargo build --quiet -p safetrack
SAFETRACK_BIN="$target/debug/safetrack" "$PY" -m pytest -q python/tests "$@"
