#!/usr/bin/env bash
# Runs each cargo-fuzz target (fuzz/) for a bounded time and exits non-zero if any found a
# crash: a panic, an input slower than FUZZ_TIMEOUT s (a hang) or one needing more than
# FUZZ_RSS_MB of memory. libFuzzer leaves such an input in fuzz/artifacts/TARGET/; make it
# a regression test in crates/dynamics/tests/bad_input.rs.
#
#   FUZZ_SECONDS    time per target, s (default 60)
#   FUZZ_TARGETS    targets to run (default: every target, `cargo fuzz list`)
#   FUZZ_SANITIZER  none (default: the code is safe Rust) or address, for cargo fuzz -s
#   FUZZ_TIMEOUT    slowest input allowed, s (default 10)
#   FUZZ_RSS_MB     memory allowed, MB (default 2048)
#   FUZZ_JOBS       targets run at once (default: the number of cores)
#   FUZZ_SEED       libFuzzer's seed (default 1: CI explores the same inputs every run, so a
#                   green run stays green until the code changes; 0 for a random one)
#
# The seed corpus: fuzz/seeds/TARGET plus, for urdf, the URDF files of the repository
# (scenario: scenarios/*.toml; sweep_spec: sweeps/*.toml). An stl input's first byte picks
# the scale, the rest is the file.
# What libFuzzer adds goes to a scratch corpus (fuzz/corpus/TARGET, not committed).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${FUZZ_SECONDS:-60}"
sanitizer="${FUZZ_SANITIZER:-none}"
timeout_s="${FUZZ_TIMEOUT:-10}"
rss_mb="${FUZZ_RSS_MB:-2048}"
seed="${FUZZ_SEED:-1}"

# The targets are built with cargo itself, with the coverage instrumentation cargo-fuzz
# would ask rustc for (its `build` without a sanitizer: sancov's counters, PC table and
# compare tracing, `--cfg fuzzing`, debug assertions), so CI need not build cargo-fuzz
# (some 70 s of a cold run). Unlike cargo-fuzz this keeps release's codegen units: the
# instrumented code runs slower than with one unit, which a 15 s run does not miss, and
# builds in about half the time. A sanitizer needs nightly flags: then cargo-fuzz is used.
triple="$(rustc -vV | sed -n 's/^host: //p')"
fuzz_target_dir="${CARGO_TARGET_DIR:-fuzz/target}"
if [ "$sanitizer" = none ]; then
  echo "== build the fuzz targets (cargo, coverage instrumentation, release)"
  RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cllvm-args=-simplifycfg-branch-fold-threshold=0 \
-Cllvm-args=-sanitizer-coverage-stack-depth --cfg fuzzing -Cdebug-assertions" \
    cargo build --quiet --manifest-path fuzz/Cargo.toml --target "$triple" --release --bins \
    --config 'profile.release.debug="line-tables-only"'
else
  if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "== installing cargo-fuzz"
    cargo install --locked cargo-fuzz
  fi
  # cargo-fuzz passes -Z flags (sanitizers); RUSTC_BOOTSTRAP lets a stable compiler take
  # them, so no nightly toolchain is needed.
  export RUSTC_BOOTSTRAP=1
fi

# Every [[bin]] of fuzz/Cargo.toml is a target (what `cargo fuzz list` prints).
targets="${FUZZ_TARGETS:-$(sed -n 's/^name = "\(.*\)"$/\1/p' fuzz/Cargo.toml | grep -vx safetrack-fuzz)}"
# Each target is one libFuzzer process on one core: they run side by side, as many at a
# time as there are cores (FUZZ_JOBS), each into its own log, printed in order after.
jobs="${FUZZ_JOBS:-$(nproc)}"
logs="$(mktemp -d)"
fuzz_one() {
  local target="$1" corpus="fuzz/corpus/$1" status=0
  mkdir -p "$corpus"
  cp -n fuzz/seeds/"$target"/* "$corpus"/ 2>/dev/null || true
  if [ "$target" = urdf ]; then
    cp -n models/*.urdf crates/dynamics/tests/models/*.urdf "$corpus"/
  fi
  if [ "$target" = scenario ]; then
    cp -n scenarios/*.toml "$corpus"/
  fi
  if [ "$target" = sweep_spec ]; then
    cp -n sweeps/*.toml "$corpus"/
  fi
  local libfuzzer_args=(-max_total_time="$seconds" -timeout="$timeout_s" -rss_limit_mb="$rss_mb"
    -seed="$seed" -max_len=65536 -print_final_stats=1)
  if [ "$sanitizer" = none ]; then
    mkdir -p "fuzz/artifacts/$target"
    "$fuzz_target_dir/$triple/release/$target" -artifact_prefix="fuzz/artifacts/$target/" \
      "$corpus" "${libfuzzer_args[@]}" >"$logs/$target.log" 2>&1 || status=$?
  else
    (cd fuzz && cargo fuzz run -s "$sanitizer" "$target" "../$corpus" -- \
      "${libfuzzer_args[@]}") >"$logs/$target.log" 2>&1 || status=$?
  fi
  echo "$status" >"$logs/$target.status"
}

running=0
for target in $targets; do
  echo "== fuzz $target for ${seconds} s (sanitizer: $sanitizer)"
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

failed=()
for target in $targets; do
  log="$logs/$target.log"
  status="$(cat "$logs/$target.status" 2>/dev/null || echo 1)"
  echo "== $target"
  # The counts: executions, time, peak memory.
  grep -E '^Done [0-9]+ runs|stat::number_of_executed_units|stat::peak_rss_mb' "$log" || true
  if [ "$status" -ne 0 ]; then
    echo "!! $target failed (exit $status):"
    grep -E 'panicked|ERROR|SUMMARY|Test unit written|timeout|out-of-memory' "$log" | head -20 || tail -40 "$log"
    failed+=("$target")
  fi
done
rm -rf "$logs"

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: crash in ${failed[*]}; inputs in fuzz/artifacts/"
  exit 1
fi
echo "fuzz: no crash"
