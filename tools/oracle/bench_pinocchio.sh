#!/usr/bin/env bash
# Build and run the Pinocchio C++ side of `safetrack bench`.
#
#   tools/oracle/bench_pinocchio.sh [URDF [REMOVED_BODY ...]]
#
# Default: $SAFETRACK_REFERENCE_SAWYER (the reference Sawyer, not in the repository), else
# models/sawyer.urdf (builtin:sawyer, the same figures), with `head` removed. Needs `pip install pin cmeel-eigen` (Pinocchio's and Boost's C++ headers
# come in the cmeel wheels that `pin` pulls in, under site-packages/cmeel.prefix;
# Eigen's headers come in cmeel-eigen). Prints one JSON object on stdout with the keys of
# `safetrack bench`: rnea_ns, crba_ns, aba_ns, gravity_ns, velocity_product_ns.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
python="${PYTHON:-python3}"
build="${BUILD_DIR:-$repo/target/oracle}"

if [ "$#" -gt 0 ]; then
  urdf="$1"
  shift
  removed=("$@")
else
  urdf="${SAFETRACK_REFERENCE_SAWYER:-$repo/models/sawyer.urdf}"
  removed=(head)
fi
echo "bench_pinocchio.sh: $urdf without ${removed[*]:-nothing}" >&2

prefix="$("$python" -c 'import os, sysconfig; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')"
for need in include/pinocchio include/eigen3 include/boost; do
  if [ ! -e "$prefix/$need" ]; then
    echo "bench_pinocchio.sh: $prefix/$need is missing: run 'pip install pin cmeel-eigen'" >&2
    exit 1
  fi
done

mkdir -p "$build"
exe="$build/bench_pinocchio"
if [ ! -x "$exe" ] || [ "$here/bench_pinocchio.cpp" -nt "$exe" ]; then
  echo "bench_pinocchio.sh: compiling $exe (g++ -O3 -march=native, 2-3 minutes)" >&2
  # Header-only build: compile definitions as in Pinocchio's exported CMake
  # targets (they fix the size of the joint variant), but not
  # PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, so every algorithm is compiled here
  # with -march=native and nothing is linked from the prebuilt libraries (whose
  # Eigen layout differs from a -march=native build's: mixing them crashes).
  g++ -std=c++17 -O3 -march=native -DNDEBUG -w \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -isystem "$prefix/include" -isystem "$prefix/include/eigen3" \
    "$here/bench_pinocchio.cpp" -o "$exe"
fi

# Pinocchio's URDF parser (Python) loads the URDF with the removed bodies (and
# their subtrees) dropped, exactly as the fixtures and the cross-check do, and
# exports the model for the C++ program.
model="$build/bench_model.txt"
PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}" "$python" - "$urdf" "$model" "${removed[@]}" <<'EOF'
import sys
from pinocchio_oracle import Oracle, export_model
export_model(Oracle(sys.argv[1], sys.argv[3:]).model, sys.argv[2])
EOF

"$exe" "$model"
