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
# Times are the best of ROUNDS (default 2) rounds of REPEAT runs (default 3) each, the rounds
# alternating the two tools (lvsim's runs, then CasADi's), so that the host's load changing
# during the command hits both alike. "total" = problem set-up + derivative build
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
ROUNDS="${ROUNDS:-2}"
# Rounds alternate the two tools (lvsim's runs, then CasADi's, ROUNDS times) so that a change
# in the host's load hits both alike; each figure is the best over all rounds.
for round in $(seq "$ROUNDS"); do
  echo "round $round/$ROUNDS, lvsim: shuttle HS 100 200 400 ..." >&2
  "$bin" examples/trajopt/betts-shuttle-crossrange.toml --method hs --repeat "$REPEAT" 100 200 400 >> "$tmp/lv_shuttle.jsonl"
  echo "lvsim with IPOPT's MUMPS instead of its own KKT solver: shuttle HS 100 200 400, Delta III ECI HS 20 ..." >&2
  "$bin" examples/trajopt/betts-shuttle-crossrange.toml --method hs --repeat "$REPEAT" --ipopt linear_solver=mumps 100 200 400 >> "$tmp/lv_shuttle_mumps.jsonl"
  echo "lvsim: Delta III ECI HS 20, ECI LGR 8x4, pitch/yaw LGR 8x4 ..." >&2
  "$bin" examples/trajopt/delta-iii-ascent-eci.toml --method hs --repeat "$REPEAT" 20 | sed 's/"method": "/"method": "ECI /' >> "$tmp/lv_d3.jsonl"
  "$bin" examples/trajopt/delta-iii-ascent-eci.toml --method hs --repeat "$REPEAT" --ipopt linear_solver=mumps 20 | sed 's/"method": "/"method": "(MUMPS) ECI /' >> "$tmp/lv_d3.jsonl"
  "$bin" examples/trajopt/delta-iii-ascent-eci.toml --method radau:4 --repeat "$REPEAT" 8 | sed 's/"method": "/"method": "ECI /' >> "$tmp/lv_d3.jsonl"
  "$bin" examples/trajopt/delta-iii-ascent.toml --method radau:4 --repeat "$REPEAT" 8 | sed 's/"method": "/"method": "pitch-yaw /' >> "$tmp/lv_d3.jsonl"
  if [[ "${SKIP_CASADI:-0}" != 1 ]]; then
    echo "round $round/$ROUNDS, CasADi ..." >&2
    SHUTTLE_N="100 200 400" DELTA3_N="20" REPEAT="$REPEAT" bash bench/trajopt/casadi/run_all.sh >&2
  fi
  cp bench/trajopt/casadi/results.json "$tmp/ca_$round.json"
done
python3 - "$tmp/lv_shuttle.jsonl" "$tmp/lv_d3.jsonl" "$tmp/lv_shuttle_mumps.jsonl" "$tmp"/ca_*.json <<'PY'
import json, sys

def best(rows, key):
    """One row per configuration (first-seen order): times the best over the rounds."""
    out = {}
    for r in rows:
        k = key(r)
        if k not in out:
            out[k] = dict(r)
        else:
            for t in ("total_s", "solve_s"):
                out[k][t] = min(out[k][t], r[t])
    return list(out.values())

lv_sh = best([json.loads(l) for l in open(sys.argv[1])], lambda r: r["intervals"])
lv_d3 = best([json.loads(l) for l in open(sys.argv[2])], lambda r: (r["method"], r["intervals"]))
lv_sh_m = best([json.loads(l) for l in open(sys.argv[3])], lambda r: r["intervals"])
cas = [json.load(open(f)) for f in sys.argv[4:]]
ca = cas[0]
for other in cas[1:]:
    for prob in ("shuttle", "delta3"):
        for r, o in zip(ca[prob]["runs"], other[prob]["runs"]):
            for t in ("time_total_s_best", "time_solve_s_best"):
                r[t] = min(r[t], o[t])
print(f"best of {len(cas)} rounds (lvsim, CasADi alternating) x REPEAT runs each")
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
