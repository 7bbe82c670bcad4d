#!/usr/bin/env bash
# CasADi side of the lvsim-trajopt benchmark: Betts' shuttle reentry and the Delta III ascent,
# both with separated Hermite-Simpson collocation and CasADi's bundled IPOPT (MUMPS).
#
#   bash bench/trajopt/casadi/run_all.sh            # writes bench/trajopt/casadi/results.json
#   REF=1 bash bench/trajopt/casadi/run_all.sh      # also rewrites the committed references in
#                                                   # crates/lvsim-trajopt/tests/data/casadi/
#
# PYTHON=... picks the interpreter. Extra knobs: SHUTTLE_N (default "100 200 400"),
# DELTA3_N (intervals per phase, default "20 40 80"), REPEAT (solves per benchmark N, default 3;
# every time and the best are recorded). Takes about 2 min on 2 shared cores.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
py="${PYTHON:-python3}"

# casadi, and scipy for the scripts' forward-simulation check of each optimum.
if ! "$py" -c 'import casadi' 2>/dev/null; then
    "$py" -m pip install -q casadi
fi
if ! "$py" -c 'import scipy' 2>/dev/null; then
    "$py" -m pip install -q scipy
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
refdir="$root/crates/lvsim-trajopt/tests/data/casadi"
sh_ref=() d3_ref=()
if [[ "${REF:-0}" == 1 ]]; then
    mkdir -p "$refdir"
    sh_ref=(--ref-out "$refdir/shuttle_ref.json")
    d3_ref=(--ref-out "$refdir/delta3_ref.json")
fi

# shellcheck disable=SC2086
"$py" "$here/shuttle.py" --n ${SHUTTLE_N:-100 200 400} --repeat "${REPEAT:-3}" --out "$tmp/shuttle.json" "${sh_ref[@]}"
# shellcheck disable=SC2086
"$py" "$here/delta3.py" --n ${DELTA3_N:-20 40 80} --repeat "${REPEAT:-3}" --out "$tmp/delta3.json" "${d3_ref[@]}"

"$py" - "$tmp/shuttle.json" "$tmp/delta3.json" "$here/results.json" <<'PY'
import json, sys
sh, d3, out = sys.argv[1:4]
res = {"shuttle": json.load(open(sh)), "delta3": json.load(open(d3))}
with open(out, "w") as fh:
    json.dump(res, fh, indent=2)
    fh.write("\n")
print(f"wrote {out}")
PY
