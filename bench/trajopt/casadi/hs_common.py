"""Shared helpers for the CasADi trajectory-optimisation benchmarks.

Both benchmark scripts (``shuttle.py``, ``delta3.py``) transcribe their
optimal-control problems with **separated Hermite-Simpson** collocation on a
uniform grid in normalised phase time tau in [0, 1] (t = t0 + tau * T):

    x_{k+1/2} - (x_k + x_{k+1})/2 - (h*T/8) * (f_k - f_{k+1})          = 0
    x_{k+1}   -  x_k              - (h*T/6) * (f_k + 4 f_{k+1/2} + f_{k+1}) = 0

with h = 1/N.  The NLP variables are the node states/controls, the midpoint
states/controls and the free times.  Everything is built as CasADi SX
expressions and handed to ``nlpsol('ipopt')`` (exact Hessian, MUMPS).
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import tempfile
import time

import casadi as ca

#: IPOPT options common to both benchmarks (exact Hessian is IPOPT's default).
IPOPT_OPTS = {
    "ipopt.tol": 1e-8,
    "ipopt.linear_solver": "mumps",
    "ipopt.hessian_approximation": "exact",
    "ipopt.max_iter": 3000,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "record_time": True,
}

# CASADI_IPOPT_EXTRA="name=value name=value": further IPOPT options (integers and floats are
# converted), e.g. "mumps_pivot_order=6" to give CasADi the MUMPS ordering lvsim uses.
for _item in os.environ.get("CASADI_IPOPT_EXTRA", "").split():
    _k, _v = _item.split("=", 1)
    for _conv in (int, float):
        try:
            _v = _conv(_v)
            break
        except ValueError:
            pass
    IPOPT_OPTS["ipopt." + _k] = _v


def hs_defects(f, x, u, xm, um, dt):
    """Separated Hermite-Simpson defects for one phase.

    f  : casadi.Function (x, u) -> xdot, SX-inlined when called on SX.
    x  : SX (nx, N+1) node states;  u  : SX (nu, N+1) node controls
    xm : SX (nx, N) midpoint states; um : SX (nu, N) midpoint controls
    dt : SX/float, step in physical time, h*T (T = phase duration)

    Returns (interp, simpson, fk_all, fm_all): two (nx, N) SX matrices of defects
    and the evaluated dynamics at nodes / midpoints.
    """
    n = x.shape[1] - 1
    fk = f.map(n + 1)(x, u)
    fm = f.map(n)(xm, um)
    f0 = fk[:, :n]
    f1 = fk[:, 1:]
    x0 = x[:, :n]
    x1 = x[:, 1:]
    interp = xm - 0.5 * (x0 + x1) - (dt / 8.0) * (f0 - f1)
    simpson = x1 - x0 - (dt / 6.0) * (f0 + 4.0 * fm + f1)
    return interp, simpson, fk, fm


def hs_control(t0, t1, u_nodes, u_mids):
    """Callable u(t): the Hermite-Simpson control interpolant (quadratic through
    u_k, u_{k+1/2}, u_{k+1} on each interval) on a uniform grid over [t0, t1]."""
    n = u_mids.shape[1]
    hstep = (t1 - t0) / n

    def u_of_t(t):
        k = min(max(int((t - t0) / hstep), 0), n - 1)
        s = (t - t0) / hstep - k  # in [0, 1]
        l0 = 2 * (s - 0.5) * (s - 1.0)
        lm = -4 * s * (s - 1.0)
        l1 = 2 * s * (s - 0.5)
        return l0 * u_nodes[:, k] + lm * u_mids[:, k] + l1 * u_nodes[:, k + 1]

    return u_of_t


def simulate(f, x0, t0, t1, n, u_of_t, xscale):
    """Integrate d(x/xscale)/dt = f(x/xscale, u(t)) from t0 to t1 (DOP853, rtol 1e-12),
    restarting at each of the n uniform grid points (the control interpolant has kinks there).

    Independent of the collocation equations: checks that the NLP's controls,
    fed to an adaptive integrator, reproduce the NLP's final state.
    Returns the final physical state."""
    import numpy as np
    from scipy.integrate import solve_ivp

    def rhs(t, xs):
        return np.array(f(xs, u_of_t(t))).ravel()

    x = np.asarray(x0, dtype=float) / xscale
    grid = np.linspace(t0, t1, n + 1)
    for ta, tb in zip(grid[:-1], grid[1:]):
        sol = solve_ivp(rhs, (ta, tb), x, method="DOP853", rtol=1e-12, atol=1e-12)
        if not sol.success:
            raise RuntimeError(sol.message)
        x = sol.y[:, -1]
    return x * xscale


def stats_summary(solver):
    """Pick the figures we report from CasADi's solver statistics."""
    st = solver.stats()
    out = {
        "iterations": int(st["iter_count"]),
        "return_status": st["return_status"],
        "success": bool(st["success"]),
    }
    for k, v in st.items():
        if k.startswith("t_wall_") or k.startswith("n_call_nlp_"):
            out[k] = v
    return out


def ipopt_version():
    """IPOPT / MUMPS version string reported by CasADi's bundled IPOPT."""
    x = ca.SX.sym("x")
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "ipopt.log")
        s = ca.nlpsol("v", "ipopt", {"x": x, "f": (x - 1) ** 2},
                      {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
                       "ipopt.output_file": path, "ipopt.file_print_level": 5})
        s(x0=0)
        with open(path) as fh:
            txt = fh.read()
    m = re.search(r"This is Ipopt version ([^\n]*)", txt)
    return m.group(1).strip() if m else "unknown"


def environment():
    return {
        "casadi_version": ca.__version__,
        "ipopt": ipopt_version(),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor_count": os.cpu_count(),
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def richardson(ns, vals):
    """Observed order and extrapolated value from three results at N, 2N, 4N."""
    (n1, n2, n3), (j1, j2, j3) = ns, vals
    assert n2 == 2 * n1 and n3 == 2 * n2
    d1, d2 = j1 - j2, j2 - j3
    p = math.log2(abs(d1 / d2)) if d2 != 0 else float("nan")
    ext = j3 + (j3 - j2) / (2**p - 1)
    return {"N": list(ns), "values": list(vals), "observed_order": p, "extrapolated": ext,
            "last_minus_extrapolated": j3 - ext}


def best_of(r):
    """Suffix for the console line when a run was repeated."""
    allt = r.get("time_total_s_all", [])
    if len(allt) < 2:
        return ""
    return (f" | best of {len(allt)}: total={r['time_total_s_best']:.3f} s "
            f"solve={r['time_solve_s_best']:.3f} s")


def write_json(path, obj):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        json.dump(obj, fh, indent=2)
        fh.write("\n")
