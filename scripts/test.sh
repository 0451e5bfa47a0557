#!/usr/bin/env bash
# Runs every test of safetrack on a fresh Debian machine: installs what the tests need
# (a virtual display and Mesa's software OpenGL for the GUI tests, Pinocchio as an
# independent oracle for the dynamics), then the Rust tests and the live cross-check.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v xvfb-run >/dev/null 2>&1 || need_apt+=(xvfb xauth)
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
if ! python3 -c "import pinocchio" >/dev/null 2>&1; then
  echo "== installing Pinocchio (test oracle only)"
  python3 -m pip install --quiet pin
fi

echo "== cross-check of 'safetrack dynamics' against Pinocchio"
cargo build -q --workspace
SAFETRACK_BIN=target/debug/safetrack python3 tools/oracle/crosscheck.py

echo "== benchmarks, run once each as smoke tests"
cargo test --workspace --benches

echo "== cargo test (workspace, under a virtual display for the GUI tests)"
xvfb-run -a -s "-screen 0 1600x1000x24" cargo test --workspace
