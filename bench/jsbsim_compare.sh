#!/usr/bin/env bash
# lvsim vs JSBSim in one command: throughput at equal fixed step and attitude error against the
# NASA NESC check-case references. Not part of the test suite (needs pip and takes a while).
#
#   bash bench/jsbsim_compare.sh                 # dt = 0.02, 0.01, 0.005 s; lvsim RK4, ABM4, AB4; ~2 min
#   bash bench/jsbsim_compare.sh --dt 0.01 --repeat-lvsim 20 --repeat-jsbsim 10 --methods ab4
#   bash bench/jsbsim_compare.sh --repeat-lvsim 200 --repeat-jsbsim 40 --rounds 5   # README figures
#   PYTHON=/path/to/venv/bin/python bash bench/jsbsim_compare.sh   # another interpreter
#
# 1. installs the jsbsim wheel (PyPI) if `import jsbsim` fails;
# 2. builds the lvsim bench binary (crates/lvsim-cli/src/bin/lvsim-bench.rs) in release mode;
# 3. runs bench/jsbsim_nesc.py, which flies both problems with both tools (lvsim with each of its
#    fixed-step methods RK4, ABM4 and AB4, JSBSim with AB4 and its defaults) and prints the table:
#    steps/s, ratio, ns per derivative evaluation and per step, attitude error vs the NESC references.
# Extra arguments go to bench/jsbsim_nesc.py (see its --help).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
if ! "$PY" -c "import jsbsim" 2>/dev/null; then
    echo "installing jsbsim (pip)…" >&2
    "$PY" -m pip install --quiet jsbsim
fi
cargo build --quiet --release -p lvsim-cli --bin lvsim-bench
exec "$PY" bench/jsbsim_nesc.py --lvsim-bench "${CARGO_TARGET_DIR:-target}/release/lvsim-bench" "$@"
