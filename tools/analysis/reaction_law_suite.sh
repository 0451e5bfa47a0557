#!/bin/bash
# The measurement runs of docs/reaction_law.md for one law, then their metrics.
#   tools/analysis/reaction_law_suite.sh OUT [--set FIELD=VALUE]...
# e.g. tools/analysis/reaction_law_suite.sh /tmp/rl/linear --set scaling.law=linear
# Runs: the seed at thresholds (2, 6), (1, 3), (0.5, 2); free motion with sensor noise and
# the wall out of reach; scenarios/pushing_wall.toml. Needs a release build of safetrack
# (SAFETRACK, default target/release/safetrack under $CARGO_TARGET_DIR or ./target).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$1
shift
bin=${SAFETRACK:-${CARGO_TARGET_DIR:-target}/release/safetrack}
run() {
  local name=$1 scenario=$2
  shift 2
  "$bin" run --scenario "$scenario" "$@" --out "$out/$name" >/dev/null
}
run 2-6 scenarios/seed.toml "$@"
run 1-3 scenarios/seed.toml "$@" --set scaling.tau_low=1 --set scaling.tau_stop=3
run 0.5-2 scenarios/seed.toml "$@" --set scaling.tau_low=0.5 --set scaling.tau_stop=2
run noise scenarios/seed.toml "$@" --set sensors.position_noise=1e-4 \
  --set sensors.velocity_noise=1e-3 --set "obstacle.point=[2,0,0]"
run pushing_wall scenarios/pushing_wall.toml "$@"
python3 tools/analysis/metrics.py "$out"/{2-6,1-3,0.5-2,noise,pushing_wall}
