"""Terminal settling velocity of a disc centred between two parallel walls.

What it computes
    For each case (channel width W, disc diameter D, densities rho_s, rho_f,
    kinematic viscosity nu, g = 9.8 m/s^2) the steady drag per unit depth F(U)
    on a disc that translates at speed U along the centreline of the channel,
    and the terminal velocity U_t solving
        F(U_t) = (rho_s - rho_f) pi (D/2)^2 g          (per unit depth)
    by secant iteration on U (to a relative residual of 1e-9).  Also the
    terminal Reynolds number Re_t = U_t D / nu, a drag curve F(U) (the
    finest-mesh secant iterates near U_t plus U/U_t = 0.25 ... 2 on the middle
    mesh level; each point records its level), a mesh-convergence record (three mesh levels,
    Richardson extrapolation) and a channel-length check (U_t with the
    upstream and downstream lengths doubled).  Writes settling_terminal.json.

Equations
    Solved in the disc's frame: the disc is fixed, the walls slide at the
    disc's speed U (in +x, i.e. the disc falls towards -x in the lab frame),
    the inflow x = -L_u is uniform u = (U, 0) (fluid at rest in the lab
    frame) and the outflow x = +L_d is do-nothing (nu du/dn - p n = 0).
    Steady incompressible Navier-Stokes, non-dimensionalised with D, U and
    rho_f:  (u . grad) u - (1/Re) Laplace u + grad p = 0, div u = 0,
    Re = U D / nu.  The dimensionless drag f(Re) = F/(rho_f U^2 D) is
    computed from the residual (volume-integral) form; F = rho_f U^2 D f.
    Because the walls are no-slip the Stokes limit exists: f ~ K/Re.
    A steady solution is computed at every Re, including Reynolds numbers at
    which the real (unsteady) wake would shed vortices or the disc would
    leave the centreline: it is the symmetric steady reference.

Elements and meshes
    Taylor-Hood P2/P1 on isoparametric triangles (fem_common), O-grid around
    the disc, graded blocks upstream/downstream.  Three levels (refine = 1,
    2, 3: cells per direction x2 then x1.5; Richardson with unequal ratios);
    finest 6e4-1.5e5 dofs.
    Newton iteration, each solve started from the previous one.

Run time
    8-15 minutes on one core (500 s in the fresh run.sh of 2026-12-13, 843 s
    on a busier day; see "run_time_s" in the JSON).

How to rerun
    bash run.sh            or, in the venv:   python settling_terminal.py
"""

import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fem_common import (NavierStokesSolver, channel_cylinder_mesh,  # noqa: E402
                        package_versions, richardson, run_date)

HERE = os.path.dirname(os.path.abspath(__file__))
G = 9.8
RHO_F = 1000.0
LEVELS = [int(s) for s in os.environ.get("SETTLING_LEVELS", "1,2,3").split(",")]
DRAG_CURVE_FACTORS = [0.25, 0.5, 0.75, 1.25, 1.5, 2.0]   # middle mesh level

# geometry groups: W/D -> list of cases.  Lengths in units of D.
GROUPS = [
    {
        "group": "paper_single_disc",
        "description": ("The paper's single settling disc (Section 3, Tables 1-2): D = 12 mm in "
                        "an 18 mm channel (W/D = 1.5), rho_s = 2000, rho_f = 1000"),
        "D": 0.012, "W": 0.018, "rho_s": 2000.0,
        "nus": [1.83e-4, 9.33e-5, 6.33e-5],
    },
    {
        "group": "paper_dkt_disc",
        "description": ("One disc of the paper's DKT case (Section 4, Table 3): D = 12 mm in a "
                        "100 mm channel, rho_s = 2500, rho_f = 1000, nu = 5e-4"),
        "D": 0.012, "W": 0.100, "rho_s": 2500.0,
        "nus": [5e-4],
    },
    {
        "group": "wd4_channel",
        "description": ("A channel four diameters wide (W = 48 mm, D = 12 mm), rho_s = 2000, "
                        "rho_f = 1000; viscosity sweep for the Reynolds-number study"),
        "D": 0.012, "W": 0.048, "rho_s": 2000.0,
        "nus": [1e-3, 5e-4, 2.5e-4, 1.83e-4, 9.33e-5, 6.33e-5],
    },
]


def lengths_for(w):
    """Upstream / downstream lengths (units of D) for channel width w = W/D."""
    return max(2.5 * w, 10.0), max(4.0 * w, 25.0)


def mesh_for(w, refine, lu, ld):
    """Mesh in units of D: channel [-lu, ld] x [0, w], disc of radius 1/2 at (0, w/2)."""
    r = 0.5
    yc = 0.5 * w
    if w <= 2.0:
        b = yc                      # the O-grid box spans the whole width
        h_box = 2 * b / 10
        return channel_cylinder_mesh(-lu, ld, w, 0.0, yc, r, b, h_box, h_far_x=1.0,
                                     n_radial=2, refine=refine)
    b = 1.0
    h_box = 2 * b / 8
    h_wall = 0.35 if w < 6 else 0.8
    return channel_cylinder_mesh(-lu, ld, w, 0.0, yc, r, b, h_box, h_far_x=1.5,
                                 h_wall=h_wall, n_radial=3, radial_first=0.1,
                                 refine=refine)


class DragSolver:
    """Dimensionless drag f(Re) for one geometry and mesh, with warm starts."""

    def __init__(self, w, refine, lu, ld):
        self.mesh, self.mstats = mesh_for(w, refine, lu, ld)
        one = lambda x, y: (1.0 + 0.0 * x, 0.0 * x)      # noqa: E731
        zero = lambda x, y: (0.0 * x, 0.0 * x)           # noqa: E731
        self.S = NavierStokesSolver(self.mesh, {"inlet": one, "bottom": one, "top": one,
                                                "cylinder": zero})
        self.cache = []   # (Re, x)
        self.solves = 0

    def _guess(self, re):
        if not self.cache:
            return None
        # nearest Reynolds number in log distance
        k = int(np.argmin([abs(np.log(re / c[0])) for c in self.cache]))
        return self.cache[k]

    def f(self, re):
        """Return (f, converged)."""
        g = self._guess(re)
        x0 = None if g is None else g[1]
        x, info = self.S.solve(1.0 / re, x0=x0, tol=1e-10)
        if not info["converged"] and g is not None:
            # continuation in log Re from the nearest converged solution
            ok = True
            xs = g[1]
            for r in np.exp(np.linspace(np.log(g[0]), np.log(re), 6))[1:]:
                xs, info = self.S.solve(1.0 / r, x0=xs, tol=1e-10)
                if not info["converged"]:
                    ok = False
                    break
            x = xs
            if not ok:
                return float("nan"), False
        self.solves += 1
        fx, fy = self.S.force(x, 1.0 / re)
        self.cache.append((re, x))
        if len(self.cache) > 12:
            self.cache.pop(0)
        return fx, info["converged"]


def terminal_re(ds, ga, re_start, slope=None, rtol=1e-9):
    """Solve h(Re) = Re^2 f(Re) = Ga, i.e. F(U) = weight, by secant iteration
    in (log Re, log h).  ``slope`` is an estimate of d ln h / d ln Re (1 in
    the Stokes limit, up to 2 at high Re) used for the second point."""
    hist = []

    def h(re):
        fv, ok = ds.f(re)
        hist.append({"Re": re, "f": fv if np.isfinite(fv) else None, "converged": ok})
        return re * re * fv, ok

    r0 = re_start
    h0, ok0 = h(r0)
    if not ok0:
        return None, hist
    if abs(h0 - ga) < rtol * ga:
        return r0, hist
    s0 = slope if slope else 1.0
    r1 = r0 * (ga / h0) ** (1.0 / s0)
    h1, ok1 = h(r1)
    for _ in range(30):
        if not ok1:
            return None, hist
        if abs(h1 - ga) < rtol * ga:
            break
        l0, l1 = np.log(r0), np.log(r1)
        g0, g1 = np.log(h0 / ga), np.log(h1 / ga)
        if g1 == g0:
            break
        l2 = l1 - g1 * (l1 - l0) / (g1 - g0)
        l2 = np.clip(l2, l1 - 1.0, l1 + 1.0)
        r0, h0 = r1, h1
        r1 = float(np.exp(l2))
        h1, ok1 = h(r1)
    return r1, hist


def local_slope(hist):
    """d ln h / d ln Re from the last two converged secant points."""
    pts = [(np.log(e["Re"]), np.log(e["Re"] ** 2 * e["f"])) for e in hist if e["converged"]]
    if len(pts) < 2 or pts[-1][0] == pts[-2][0]:
        return None
    return (pts[-1][1] - pts[-2][1]) / (pts[-1][0] - pts[-2][0])


def case_name(group, nu):
    return f"{group}_nu{nu:.3g}"


def write_json(out_cases, t_all, complete):
    """Write settling_terminal.json (also after each group, so partial runs keep results)."""
    out = {
        "case": "Terminal settling velocity of a disc centred between two walls (steady, 2D)",
        "script": "settling_terminal.py",
        "generated": run_date(),
        "package_versions": package_versions(),
        "method": ("Disc frame: disc fixed, walls sliding at U, uniform inflow U upstream, "
                   "do-nothing outflow; steady Navier-Stokes, Taylor-Hood P2/P1, Newton; drag "
                   "by the residual (volume-integral) form; U_t from F(U_t) = (rho_s - rho_f) "
                   "pi r^2 g by secant iteration"),
        "units": {"U_t_m_s": "m/s", "F_N_per_m": "N per metre of depth", "lengths": "m",
                  "nu_m2_s": "m^2/s"},
        "cases": out_cases,
        "complete": complete,
        "run_time_s": time.time() - t_all,
    }
    with open(os.path.join(HERE, "settling_terminal.json"), "w") as fh:
        json.dump(out, fh, indent=1, allow_nan=False)
    return out


def main():
    t_all = time.time()
    out_cases = []
    # SETTLING_RESUME=1 keeps the groups already complete in settling_terminal.json (a run
    # interrupted after some groups continues where it stopped).
    done = set()
    path = os.path.join(HERE, "settling_terminal.json")
    if os.environ.get("SETTLING_RESUME") == "1" and os.path.exists(path):
        with open(path) as fh:
            old = json.load(fh)
        for grp in GROUPS:
            names = {case_name(grp["group"], nu) for nu in grp["nus"]}
            have = [c for c in old.get("cases", []) if c.get("name") in names]
            if len(have) == len(names):
                out_cases += have
                done.add(grp["group"])
    for grp in GROUPS:
        if grp["group"] in done:
            print(f"[{grp['group']}] kept from the previous run", flush=True)
            continue
        D, W, rho_s = grp["D"], grp["W"], grp["rho_s"]
        w = W / D
        lu, ld = lengths_for(w)
        weight = (rho_s - RHO_F) * np.pi * (D / 2) ** 2 * G     # N/m
        # cases sorted by Galileo-like number Ga = Re^2 f at terminal state
        cases = []
        for nu in grp["nus"]:
            ga = weight / (RHO_F * nu ** 2 / D)
            cases.append({"nu": nu, "Ga": ga, "levels": []})
        order = np.argsort([c["Ga"] for c in cases])
        level_solvers = {}
        for ref in LEVELS:
            t0 = time.time()
            ds = DragSolver(w, ref, lu, ld)
            level_solvers[ref] = ds
            # Stokes-limit coefficient K = Re f at Re = 1e-4
            fK, _ = ds.f(1e-4)
            K = 1e-4 * fK
            re_prev = None
            for i in order:
                c = cases[i]
                if c["levels"] and c["levels"][-1]["Re_t"] is not None:
                    # warm start from the previous (coarser) level
                    prev = c["levels"][-1]
                    re_start, slope = prev["Re_t"], prev["slope"]
                elif re_prev is not None:
                    re_start = re_prev * (c["Ga"] / ga_prev) ** (1.0 / (slope_prev or 1.0))
                    slope = slope_prev
                else:
                    re_start, slope = c["Ga"] / K, 1.0
                re_t, hist = terminal_re(ds, c["Ga"], re_start, slope)
                sl = local_slope(hist) or slope
                rec = {"refine": ref, "mesh": {**ds.mstats, **ds.S.stats()},
                       "K_stokes": K, "Re_t": re_t,
                       "U_t": None if re_t is None else re_t * c["nu"] / D,
                       "converged": re_t is not None, "slope": sl, "secant_history": hist}
                c["levels"].append(rec)
                if re_t is not None:
                    re_prev, ga_prev, slope_prev = re_t, c["Ga"], sl
                print(f"[{grp['group']}] refine {ref} nu={c['nu']:.3g}: Re_t={re_t} "
                      f"U_t={rec['U_t']} ({len(hist)} solves, {time.time() - t0:.0f} s)", flush=True)
            print(f"[{grp['group']}] level {ref} done in {time.time() - t0:.1f} s "
                  f"({ds.S.N} dofs)", flush=True)
        finest = level_solvers[LEVELS[-1]]
        # drag curve on the finest mesh and channel-length check on the middle mesh
        mid_ref = LEVELS[-2]
        middle = level_solvers[mid_ref]
        ds_long = DragSolver(w, mid_ref, 2 * lu, 2 * ld)
        for i in order:
            c = cases[i]
            fin = c["levels"][-1]
            curve = {"U": [], "F": [], "Re": [], "converged": [], "refine": []}
            pts = []
            if fin["converged"]:
                # the finest-level secant iterates (close to U_t) ...
                pts += [(e["Re"], e["f"], e["converged"], LEVELS[-1])
                        for e in fin["secant_history"]]
                # ... and a wider sweep on the middle level (mesh error ~1e-3, see levels)
                for fac in DRAG_CURVE_FACTORS:
                    re = fac * fin["Re_t"]
                    fv, ok = middle.f(re)
                    pts.append((re, fv, ok, mid_ref))
            for re, fv, ok, lvl in sorted(pts):
                if not ok or fv is None or not np.isfinite(fv):
                    curve.setdefault("failed_Re", []).append(re)
                    continue
                U = re * c["nu"] / D
                curve["U"].append(U)
                curve["F"].append(RHO_F * U * U * D * fv)
                curve["Re"].append(re)
                curve["converged"].append(bool(ok))
                curve["refine"].append(lvl)
            c["drag_curve"] = curve
            mid = c["levels"][LEVELS.index(mid_ref)]
            if mid["converged"]:
                re_long, _ = terminal_re(ds_long, c["Ga"], mid["Re_t"], mid["slope"])
            else:
                re_long = None
            c["length_check"] = {
                "refine": mid_ref,
                "upstream_length_m": [lu * D, 2 * lu * D],
                "downstream_length_m": [ld * D, 2 * ld * D],
                "U_t": [mid["U_t"], None if re_long is None else re_long * c["nu"] / D],
            }
            if re_long is not None and mid["U_t"]:
                c["length_check"]["relative_change"] = abs(re_long * c["nu"] / D - mid["U_t"]) / mid["U_t"]
            print(f"[{grp['group']}] nu={c['nu']:.3g}: length check {c['length_check'].get('relative_change')}",
                  flush=True)
        for c in cases:
            ut = [lv["U_t"] for lv in c["levels"]]
            conv_ok = all(u is not None for u in ut)
            mc = {"refine": LEVELS, "U_t": ut}
            if conv_ok:
                mc.update(richardson(ut, refine=LEVELS))
            fin = c["levels"][-1]
            out_cases.append({
                "name": case_name(grp["group"], c["nu"]),
                "group": grp["group"],
                "description": grp["description"],
                "channel_width_m": W,
                "diameter_m": D,
                "rho_s_kg_m3": rho_s,
                "rho_f_kg_m3": RHO_F,
                "nu_m2_s": c["nu"],
                "g_m_s2": G,
                "weight_per_depth_N_m": weight,
                "upstream_length_m": lu * D,
                "downstream_length_m": ld * D,
                "converged": bool(fin["converged"]),
                "U_t_m_s": fin["U_t"],
                "Re_t": fin["Re_t"],
                "K_stokes": fin["K_stokes"],
                "drag_curve": {"U_m_s": c["drag_curve"]["U"], "F_N_per_m": c["drag_curve"]["F"],
                               "Re": c["drag_curve"]["Re"],
                               "refine": c["drag_curve"]["refine"],
                               "not_converged_Re": c["drag_curve"].get("failed_Re", []),
                               "converged": c["drag_curve"]["converged"]},
                "mesh_convergence": mc,
                "length_check": c["length_check"],
                "levels": [{k: v for k, v in lv.items() if k != "secant_history"} | {
                    "solves": len(lv["secant_history"])} for lv in c["levels"]],
                "note": ("Steady symmetric solution (the disc held on the centreline). At the "
                         "higher Re_t the real flow may be unsteady or the disc may drift off the "
                         "centreline; this remains the symmetric steady reference."),
            })
        write_json(out_cases, t_all, complete=False)
        print(f"[{grp['group']}] written ({time.time() - t_all:.0f} s)", flush=True)
    out = write_json(out_cases, t_all, complete=True)
    for c in out_cases:
        mc = c["mesh_convergence"]
        print(f"{c['name']}: U_t = {c['U_t_m_s']} m/s Re_t = {c['Re_t']} "
              f"rel.err = {mc.get('relative_error_estimate')}  length change = "
              f"{c['length_check'].get('relative_change')}")
    print(f"total {out['run_time_s']:.1f} s")


if __name__ == "__main__":
    main()
