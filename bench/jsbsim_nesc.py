#!/usr/bin/env python3
"""lvsim against JSBSim: throughput at equal fixed step and attitude error vs the NESC references.

Run through `bash bench/jsbsim_compare.sh` (which installs jsbsim and builds the lvsim bench
binary); by hand: `python3 bench/jsbsim_nesc.py --lvsim-bench target/release/lvsim-bench`.

Problems
--------
1. NESC check case 2 (NASA/TM-2015-218675), tumbling brick, no aero, rotating WGS-84 + J2,
   30 s. lvsim: `examples/nesc/atmos_02_tumbling_brick.toml`, flown with each of its
   fixed-step methods (`--methods`, default RK4, ABM4 and AB4; lvsim-bench --method). JSBSim: the deck
   `data/jsbsim/aircraft/nesc_brick/` (aircraft XML + initial state written for this benchmark
   from data/nesc/models/brick_inertia.dml); the inertial body rates [10, 20, 30] deg/s are set
   through JSBSim's Earth-relative `ic/p-rad_sec` … (p minus the Earth rate, which lies along
   body x = north at lat 0 with zero Euler angles).
2. JSBSim's own `ball` (the wheel's aircraft/ball/ball.xml, initial condition reset01.xml as in
   its scripts/cannonball.xml), 30 s. lvsim: `examples/jsbsim-ball.toml`. No independent
   reference: reported is lvsim − JSBSim.

JSBSim settings: gravity model WGS-84 with J2 (`simulation/gravity-model` = 1, its default,
set explicitly), rotating Earth (its default). JSBSim has no Runge–Kutta integrator (its
choices, `FGPropagate::eIntegrateType`: rect Euler, trapezoidal, Adams–Bashforth 2–5, Buss,
local linearization). The nearest to RK4 in order is Adams–Bashforth 4 (value 5), set for all
four `simulation/integrator/{rate,position}/{rotational,translational}`; JSBSim 1.3.3's defaults
(Euler / AB2 / Euler / AB3) are flown too for the brick. An AB method makes one derivative
evaluation per step, RK4 four: steps/s and ns per evaluation are both printed.

Timing: each tool flies each problem `--repeat` times, interleaved in `--rounds` rounds (a
round: JSBSim's share of its runs, then lvsim's), so that a drift of the shared machine's
speed affects both tools alike; the best (least disturbed) run is reported, with the median
alongside (of the per-round medians). lvsim is timed inside its binary around `run()` (which
includes output recording every 0.1 s and event detection); JSBSim around the Python loop of
`fdm.run()` calls, which includes reading the attitude and position properties every 0.1 s and
the Python → C++ call per step (measured separately with a trivial property read and printed, so
it can be subtracted). Model loading and initialisation are outside the timed region for both.

Attitude error: 3-2-1 Euler angles (roll, pitch, yaw; wrapped to ±180°), the largest component.
"vs median @30 s": against the median of the NESC tools at 30 s (sims 01, 02, 04, 05, 06);
"max vs sim 04": largest over the 0.1-s samples of the run against sim 04 (the tool lvsim matches
best; the case's pitch stays below 38°, far from the 3-2-1 singularity).
"""

import argparse
import contextlib
import csv
import math
import os
import statistics
import subprocess
import sys
import time

import jsbsim

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
NESC_DIR = os.path.join(ROOT, "crates/lvsim/tests/data/nesc/Atmos_02_TumblingBrickNoDamping")
BRICK_CASE = os.path.join(ROOT, "examples/nesc/atmos_02_tumbling_brick.toml")
BALL_CASE = os.path.join(ROOT, "examples/jsbsim-ball.toml")
DECK_AIRCRAFT = os.path.join(ROOT, "data/jsbsim/aircraft")
T_END_S = 30.0
OMEGA_E = 7.292115e-5  # rad/s, as in the NESC cases and JSBSim's FGInertial
FT = 0.3048
R_EQ_M = 6378137.0
EULER = ("roll", "pitch", "yaw")
INTEGRATORS = {
    "AB4": {k: 5 for k in ("rate/rotational", "rate/translational",
                            "position/rotational", "position/translational")},
    "default": None,  # JSBSim 1.3.3: Euler / AB2 / Euler / AB3
}


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


@contextlib.contextmanager
def quiet():
    """JSBSim prints its model summary on stdout while loading: send fd 1 to /dev/null."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def jsbsim_fdm(problem, integrator, dt):
    with quiet():
        if problem == "brick":
            f = jsbsim.FGFDMExec(None)
            f.set_debug_level(0)
            f.set_aircraft_path(DECK_AIRCRAFT)
            ok = f.load_model("nesc_brick") and f.load_ic("case02", True)
            # NESC: inertial rates [10, 20, 30] deg/s; JSBSim's IC rates are Earth-relative.
            f["ic/p-rad_sec"] = math.radians(10.0) - OMEGA_E
            f["ic/q-rad_sec"] = math.radians(20.0)
            f["ic/r-rad_sec"] = math.radians(30.0)
        else:
            f = jsbsim.FGFDMExec(None)  # the wheel's own aircraft/ and scripts/
            f.set_debug_level(0)
            ok = f.load_model("ball") and f.load_ic("reset01", True)
        if not ok:
            raise SystemExit(f"JSBSim: could not load the {problem} model")
        f.disable_output()  # ball.xml declares a CSV output (BallOut.csv in the cwd)
        f["simulation/gravity-model"] = 1  # WGS-84 with J2
        if INTEGRATORS[integrator]:
            for k, v in INTEGRATORS[integrator].items():
                f["simulation/integrator/" + k] = v
        f.set_dt(dt)
        f.run_ic()
    return f


def jsbsim_sample(f):
    return {
        "time_s": f["simulation/sim-time-sec"],
        "roll": f["attitude/phi-deg"],
        "pitch": f["attitude/theta-deg"],
        "yaw": f["attitude/psi-deg"],
        "alt_m": f["position/geod-alt-ft"] * FT,
        "lat_deg": f["position/lat-geod-deg"],
        "lon_deg": f["position/long-gc-deg"],
    }


def run_jsbsim(problem, integrator, dt, repeat):
    n = round(T_END_S / dt)
    every = max(1, round(0.1 / dt))
    times, rows = [], None
    for _ in range(repeat):
        f = jsbsim_fdm(problem, integrator, dt)
        out = [jsbsim_sample(f)]
        t0 = time.perf_counter()
        for i in range(1, n + 1):
            f.run()
            if i % every == 0:
                out.append(jsbsim_sample(f))
        times.append(time.perf_counter() - t0)
        rows = out
    best, med = min(times), statistics.median(times)
    return {"steps": n, "evaluations": n, "best_s": best, "steps_per_s": n / best,
            "steps_per_s_median": n / med, "ns_per_eval": best * 1e9 / n, "rows": rows}


def merge_runs(acc, new):
    """Best over the rounds so far; the median as the median of the rounds' medians."""
    new = dict(new)
    new["_medians"] = [new["steps"] / new["steps_per_s_median"]]
    if acc is None:
        return new
    best = new if new["best_s"] < acc["best_s"] else acc
    out = dict(best)
    out["_medians"] = acc["_medians"] + new["_medians"]
    med = statistics.median(out["_medians"])
    out["steps_per_s_median"] = out["steps"] / med
    return out


def python_call_overhead_s():
    """Cost of one Python → JSBSim call that does no work (a property read), best of 5."""
    with quiet():
        f = jsbsim.FGFDMExec(None)
        f.set_debug_level(0)
        f.load_model("ball")
        f.disable_output()
        f.run_ic()
    n, best = 100000, float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            f.get_sim_time()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def run_lvsim(binary, case, dt, repeat, csv_path, method):
    cmd = [binary, case, "--repeat", str(repeat), "--dt", repr(dt), "--method", method,
           "--csv", csv_path]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"lvsim-bench failed: {res.stderr.strip()}")
    kv = dict(item.split("=", 1) for item in res.stdout.split())
    out = {k: float(v) for k, v in kv.items()}
    rows = []
    with open(csv_path) as fh:
        for r in csv.DictReader(fh):
            rows.append({
                "time_s": float(r["time_s"]),
                "roll": float(r["roll_deg"]),
                "pitch": float(r["pitch_deg"]),
                "yaw": float(r["yaw_deg"]),
                "alt_m": float(r["altitude_m"]),
                "lat_deg": float(r["latitude_deg"]),
                "lon_deg": float(r["longitude_deg"]),
            })
    out["rows"] = rows
    return out


def nesc_refs():
    """{sim id: {time ms: {roll, pitch, yaw}}} on the shared 0.1-s grid."""
    refs = {}
    for name in sorted(os.listdir(NESC_DIR)):
        sim = name.rsplit("_", 1)[1].split(".")[0]
        d = {}
        with open(os.path.join(NESC_DIR, name)) as fh:
            for r in csv.DictReader(fh):
                ms = round(float(r["time"]) * 1000)
                if ms % 100:
                    continue
                d[ms] = {"roll": float(r["eulerAngle_deg_Roll"]),
                         "pitch": float(r["eulerAngle_deg_Pitch"]),
                         "yaw": float(r["eulerAngle_deg_Yaw"])}
        refs[sim] = d
    return refs


def by_ms(rows):
    return {round(r["time_s"] * 1000): r for r in rows}


def attitude_errors(rows, refs):
    """(largest component vs the tools' median at 30 s, largest over the run vs sim 04) in deg."""
    ours = by_ms(rows)
    end = ours[round(T_END_S * 1000)]
    e_med = 0.0
    for c in EULER:
        d = sorted(wrap(refs[s][30000][c] - end[c]) for s in refs if 30000 in refs[s])
        e_med = max(e_med, abs(statistics.median(d)))
    e04 = 0.0
    for ms, ref in refs["04"].items():
        if ms in ours:
            e04 = max(e04, max(abs(wrap(ours[ms][c] - ref[c])) for c in EULER))
    return e_med, e04


def cross_diff(a_rows, b_rows):
    """Largest attitude (deg) and position (m) difference between two runs over the samples."""
    a, b = by_ms(a_rows), by_ms(b_rows)
    da = dp = 0.0
    for ms, ra in a.items():
        rb = b.get(ms)
        if rb is None:
            continue
        da = max(da, max(abs(wrap(ra[c] - rb[c])) for c in EULER))
        dn = math.radians(ra["lat_deg"] - rb["lat_deg"]) * R_EQ_M
        de = math.radians(wrap(ra["lon_deg"] - rb["lon_deg"])) * R_EQ_M * math.cos(
            math.radians(ra["lat_deg"]))
        dp = max(dp, math.sqrt(dn * dn + de * de + (ra["alt_m"] - rb["alt_m"]) ** 2))
    return da, dp


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lvsim-bench", required=True, help="path of the lvsim-bench binary")
    ap.add_argument("--dt", type=float, nargs="+", default=[0.02, 0.01, 0.005],
                    help="fixed step(s), s")
    ap.add_argument("--repeat-lvsim", type=int, default=100)
    ap.add_argument("--repeat-jsbsim", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=5,
                    help="interleaved rounds the runs of both tools are split into")
    ap.add_argument("--out", default=os.path.join(ROOT, "target/jsbsim-bench"))
    ap.add_argument("--methods", nargs="+", default=["rk4", "abm4", "ab4"],
                    choices=["rk4", "abm4", "ab4"], help="lvsim fixed-step methods to fly")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    a.lvsim_bench = os.path.abspath(a.lvsim_bench)
    # ball.xml declares a CSV output that JSBSim creates in the working directory at load time
    # (disable_output() only stops the writes): keep it in the scratch directory.
    os.chdir(a.out)
    refs = nesc_refs()

    print(f"JSBSim {jsbsim.__version__} (Python bindings), lvsim release build; "
          f"best of {a.repeat_lvsim} (lvsim) / {a.repeat_jsbsim} (JSBSim) runs of 30 s each")
    hdr = (f"{'problem':<12} {'dt s':>6} {'lvsim':>5} {'JSBSim':>7} {'lvsim steps/s':>15} "
           f"{'JSBSim steps/s':>15} {'ratio':>6} {'ms/30 s':>13} {'lvsim ns/eval':>13} "
           f"{'lvsim ns/step':>13} {'JSBSim ns/step':>14} "
           f"{'lvsim att. err':>19} {'JSBSim att. err':>19}")
    print(hdr)
    print(f"{'':<12} {'':>6} {'int.':>5} {'int.':>7} {'(median)':>15} {'(median)':>15} {'':>6} "
          f"{'lv / JSB':>13} {'':>13} {'':>13} {'':>14}"
          f" {'med@30s/max s04':>19} {'med@30s/max s04':>19}")
    notes = []
    for dt in a.dt:
        for problem, case in (("NESC brick", BRICK_CASE), ("JSBSim ball", BALL_CASE)):
            key = "brick" if problem == "NESC brick" else "ball"
            ints = ("AB4", "default") if key == "brick" else ("AB4",)
            rounds = max(1, a.rounds)
            per_js = max(1, a.repeat_jsbsim // rounds)
            per_lv = max(1, a.repeat_lvsim // rounds)
            jss, lvs = {}, {}
            for _ in range(rounds):
                for integ in ints:
                    jss[integ] = merge_runs(jss.get(integ), run_jsbsim(key, integ, dt, per_js))
                for method in a.methods:
                    csv_path = os.path.join(a.out, f"lvsim_{key}_{method}_dt{dt:g}.csv")
                    lvs[method] = merge_runs(lvs.get(method), run_lvsim(
                        a.lvsim_bench, case, dt, per_lv, csv_path, method))
            for method in a.methods:
                lv = lvs[method]
                for integ in ints:
                    js = jss[integ]
                    ratio = lv["steps_per_s"] / js["steps_per_s"]
                    if key == "brick":
                        le = "%.1e / %.1e" % attitude_errors(lv["rows"], refs)
                        je = "%.1e / %.1e" % attitude_errors(js["rows"], refs)
                    else:
                        le = je = "n/a"
                        da, dp = cross_diff(lv["rows"], js["rows"])
                        notes.append(f"ball dt {dt:g} s, lvsim {method.upper()} vs JSBSim {integ}: "
                                     f"max |Δattitude| {da:.1e} deg, max |Δposition| {dp:.2e} m "
                                     "over 30 s")
                    print(f"{problem:<12} {dt:>6g} {method.upper():>5} {integ:>7} "
                          f"{lv['steps_per_s']:>8.3g} ({lv['steps_per_s_median']:.2g}) "
                          f"{js['steps_per_s']:>8.3g} ({js['steps_per_s_median']:.2g}) {ratio:>6.1f} "
                          f"{lv['best_s'] * 1e3:>6.2f} / {js['best_s'] * 1e3:<5.2f}"
                          f"{lv['ns_per_eval']:>13.0f} {lv['best_s'] * 1e9 / lv['steps']:>13.0f} "
                          f"{js['ns_per_eval']:>14.0f} {le:>19} {je:>19}")
    ov = python_call_overhead_s()
    print()
    print("ratio = lvsim steps/s / JSBSim steps/s; ms/30 s = best wall time of one 30-s run; "
          "attitude errors in degrees.")
    print("lvsim: RK4 makes 4 derivative evaluations per step (+1 per output sample), ABM4 "
          "(PECE) 2, AB4 1, each Adams method after an RK4 start of 3 steps; ns/eval = best run "
          "time / evaluations, ns/step = best run time / steps (both include integration, "
          "event checks and output recording).")
    print("JSBSim: Adams-Bashforth, 1 evaluation (one pass over all its models) per step; "
          f"ns/step including one Python call per step (~{ov * 1e9:.0f} ns measured "
          "for a no-op property read).")
    for n in notes:
        print(n)


if __name__ == "__main__":
    main()
