#!/usr/bin/env bash
# lvsim-trajopt vs CasADi on the issue's benchmark problems, side by side, in one command:
#
#   bash bench/trajopt_compare.sh
#
# - Betts' shuttle (max crossrange), separated Hermite–Simpson, N = 100, 200, 400 on both sides
#   (same transcription; lvsim's model is its general 3-DOF vehicle model, CasADi's the
#   textbook equations).
# - Delta III ascent: CasADi with Hermite–Simpson, 20 intervals per phase; lvsim with the
#   benchmark's own formulation (examples/trajopt/delta-iii-ascent-eci.toml: ECI states,
#   thrust-axis controls, the benchmark's guess) in HS 20 (CasADi's transcription) and LGR
#   (8 intervals × degree 4 per phase), and its pitch/yaw file's LGR 8 × 4 (see README).
# lvsim runs with its default KKT solver (lvsim_sparse, `linear_solver = "lvsim"`) and, for
# comparison, with IPOPT's MUMPS (`linear_solver = "mumps"`, what CasADi's IPOPT uses).
# Times are the best of REPEAT runs (default 3). "total" = problem set-up + derivative build
# + solve; "solve" = time inside IPOPT (including the derivative evaluations it calls).
# Needs python3 (pip installs casadi and scipy if missing) and IPOPT (scripts/setup.sh).
# SKIP_CASADI=1 reuses bench/trajopt/casadi/results.json from an earlier run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
REPEAT="${REPEAT:-3}"
cargo build --release -q -p lvsim-trajopt --bin lvsim-trajopt-bench
bin=target/release/lvsim-trajopt-bench
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "lvsim: shuttle HS 100 200 400 ..." >&2
"$bin" examples/trajopt/betts-shuttle-crossrange.toml --method hs --repeat "$REPEAT" 100 200 400 > "$tmp/lv_shuttle.jsonl"
echo "lvsim with IPOPT's MUMPS instead of its own KKT solver: shuttle HS 100 200 400, Delta III ECI HS 20 ..." >&2
"$bin" examples/trajopt/betts-shuttle-crossrange.toml --method hs --repeat "$REPEAT" --ipopt linear_solver=mumps 100 200 400 > "$tmp/lv_shuttle_mumps.jsonl"
echo "lvsim: Delta III ECI HS 20, ECI LGR 8x4, pitch/yaw LGR 8x4 ..." >&2
"$bin" examples/trajopt/delta-iii-ascent-eci.toml --method hs --repeat "$REPEAT" 20 | sed 's/"method": "/"method": "ECI /' > "$tmp/lv_d3.jsonl"
"$bin" examples/trajopt/delta-iii-ascent-eci.toml --method hs --repeat "$REPEAT" --ipopt linear_solver=mumps 20 | sed 's/"method": "/"method": "(MUMPS) ECI /' >> "$tmp/lv_d3.jsonl"
"$bin" examples/trajopt/delta-iii-ascent-eci.toml --method radau:4 --repeat "$REPEAT" 8 | sed 's/"method": "/"method": "ECI /' >> "$tmp/lv_d3.jsonl"
"$bin" examples/trajopt/delta-iii-ascent.toml --method radau:4 --repeat "$REPEAT" 8 | sed 's/"method": "/"method": "pitch-yaw /' >> "$tmp/lv_d3.jsonl"
echo "CasADi ..." >&2
if [[ "${SKIP_CASADI:-0}" != 1 ]]; then
  SHUTTLE_N="100 200 400" DELTA3_N="20" REPEAT="$REPEAT" bash bench/trajopt/casadi/run_all.sh >&2
fi
python3 - "$tmp/lv_shuttle.jsonl" "$tmp/lv_d3.jsonl" bench/trajopt/casadi/results.json "$tmp/lv_shuttle_mumps.jsonl" <<'PY'
import json, sys
lv_sh = [json.loads(l) for l in open(sys.argv[1])]
lv_d3 = [json.loads(l) for l in open(sys.argv[2])]
ca = json.load(open(sys.argv[3]))
lv_sh_m = [json.loads(l) for l in open(sys.argv[4])]
print("\nShuttle, max crossrange (published 34.1412 deg, 2008.59 s); lvsim with its own KKT solver")
print(f"{'N':>5} | {'lvsim it':>8} {'theta_f deg':>14} {'total s':>8} {'solve s':>8} | {'CasADi it':>9} {'theta_f deg':>14} {'total s':>8} {'solve s':>8} | {'total ratio':>11} {'solve ratio':>11}")
for r in lv_sh:
    c = next(x for x in ca["shuttle"]["runs"] if x["N"] == r["intervals"])
    print(f"{r['intervals']:>5} | {r['iterations']:>8} {-r['objective']:>14.9f} {r['total_s']:>8.3f} {r['solve_s']:>8.3f} | "
          f"{c['iterations']:>9} {c['theta_f_deg']:>14.9f} {c['time_total_s_best']:>8.3f} {c['time_solve_s_best']:>8.3f} | "
          f"{c['time_total_s_best']/r['total_s']:>11.3f} {c['time_solve_s_best']/r['solve_s']:>11.3f}")
print("  (ratio = CasADi time / lvsim time; > 1 means lvsim is faster)")
print("  lvsim with IPOPT's MUMPS (linear_solver = mumps), for comparison:")
for r in lv_sh_m:
    c = next(x for x in ca["shuttle"]["runs"] if x["N"] == r["intervals"])
    print(f"{r['intervals']:>5} | {r['iterations']:>8} {-r['objective']:>14.9f} {r['total_s']:>8.3f} {r['solve_s']:>8.3f} | "
          f"{'':>9} {'':>14} {'':>8} {'':>8} | "
          f"{c['time_total_s_best']/r['total_s']:>11.3f} {c['time_solve_s_best']/r['solve_s']:>11.3f}")
print("\nDelta III, max final mass (published 7529.712287 kg)")
c = ca["delta3"]["runs"][0]
print(f"  CasADi HS {c['N_per_phase']}/phase: it {c['iterations']}, m_f {c.get('m_f_kg', c.get('mf_kg', float('nan'))):.6f} kg, total {c['time_total_s_best']:.3f} s, solve {c['time_solve_s_best']:.3f} s")
for r in lv_d3:
    print(f"  lvsim {r['method']} {r['intervals']}/phase: it {r['iterations']}, m_f {-r['objective']:.6f} kg, {r['status']}, total {r['total_s']:.3f} s, solve {r['solve_s']:.3f} s, "
          f"total ratio {c['time_total_s_best']/r['total_s']:.3f}, solve ratio {c['time_solve_s_best']/r['solve_s']:.3f}")
PY
