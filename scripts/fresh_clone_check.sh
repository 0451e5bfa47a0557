#!/usr/bin/env bash
# Proves that a fresh clone passes the README's test command: clones this checkout's HEAD
# into a new temporary folder, with nothing beside it, and runs scripts/test.sh there.
# Run by .ci/run as its last step, the one that runs the test command (from
# scripts/test.sh it would recurse). Only committed
# work is checked. The clone builds into this checkout's target directory, so only the
# workspace crates are compiled again (their sources moved); dependencies are reused.
set -euo pipefail
repo="$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
commit="$(git -C "$repo" rev-parse HEAD)"
target="$(cd "$repo" && cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
git clone -q --no-checkout "$repo" "$tmp/x"
git -C "$tmp/x" checkout -q --detach "$commit"
if [ -n "$(git -C "$repo" status --porcelain --untracked-files=no)" ]; then
  echo "fresh_clone_check.sh: uncommitted changes in $repo are not part of this check"
fi
echo "== fresh clone of $commit in $tmp/x (alone in its folder), building into $target"
CARGO_TARGET_DIR="$target" "$tmp/x/scripts/test.sh"
