"""Schaefer-Turek 2D-1 benchmark (steady flow around a cylinder, Re = 20).

What it computes
    C_D, C_L, the pressure difference dp = p(0.15,0.2) - p(0.25,0.2), the
    recirculation length L_a, velocity profiles u(y), v(y) on the lines
    x = 0.15, 0.25, 0.3, 0.5, 1.0 (fluid part only, 81 points each) and p(x)
    along y = 0.2 (fluid part only), on a sequence of meshes, and writes
    schaefer_turek_2d1.json with a mesh-convergence record.

Equations
    Steady incompressible Navier-Stokes, rho = 1, nu = 1e-3:
        (u . grad) u - nu Laplace u + grad p = 0,  div u = 0
    on [0, 2.2] x [0, 0.41] minus the disc of diameter D = 0.1 centred at
    (0.2, 0.2).  Inflow u(0,y) = 4 U y (0.41 - y)/0.41^2, U = 0.3 (mean 0.2,
    Re = 0.2*0.1/1e-3 = 20); no slip on the walls y = 0, 0.41 and on the
    cylinder; do-nothing outflow nu du/dn - p n = 0 at x = 2.2.
    C_D = 2 F_x/(rho Ubar^2 D), C_L = 2 F_y/(rho Ubar^2 D) with Ubar = 0.2.
    Forces from the volume-integral form: F = -R(u_h,p_h)[v_d] where R is the
    momentum residual and v_d the finite-element function equal to e_x (e_y)
    on the cylinder and zero on the other Dirichlet boundaries.

Elements and meshes
    Taylor-Hood P2/P1 on an isoparametric (curved, quadratic) triangular
    mesh, block-structured (O-grid around the cylinder, graded tensor blocks
    elsewhere; see fem_common.channel_cylinder_mesh), fine around the
    cylinder (64 cells per box side, 256 on the circle at the finest level)
    and coarser downstream.  Levels refine = 1, 2, 4 multiply the number of cells per direction (h halves each
    level).  Newton iteration from the Stokes solution, stopped at a relative
    update below 1e-10; direct sparse LU (SuperLU, COLAMD ordering) solves.
    Finest level: about 2e5 unknowns.

Run time
    3-10 minutes on one (shared) core (174 s in the fresh run.sh of 2026-12-13;
    the finest level dominates); see
    "run_time_s" in the JSON.

How to rerun
    bash run.sh            (creates .venv, installs requirements, runs all)
    or, inside the venv:   OMP_NUM_THREADS=1 python schaefer_turek_2d1.py
"""

import json
import os
import sys
import time

import numpy as np
from scipy.optimize import brentq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fem_common import (NavierStokesSolver, channel_cylinder_mesh,  # noqa: E402
                        package_versions, richardson, run_date)

HERE = os.path.dirname(os.path.abspath(__file__))
LEVELS = [int(s) for s in os.environ.get("ST_LEVELS", "1,2,4").split(",")]

H = 0.41
L = 2.2
XC, YC, R = 0.2, 0.2, 0.05
UMAX = 0.3
UBAR = 2.0 * UMAX / 3.0
NU = 1e-3
D = 0.1
COEF = 2.0 / (UBAR ** 2 * D)   # = 500

PUBLISHED = {
    "source": ("Schaefer, M. & Turek, S. (1996), 'Benchmark computations of laminar flow "
               "around a cylinder', Notes Numer. Fluid Mech. 52, 547-566; reference values "
               "from the FeatFlow benchmark pages (featflow.de, 'DFG benchmark 2D-1')"),
    "C_D": 5.57953523384,
    "C_L": 0.010618948146,
    "delta_p": 0.11752016697,
    "intervals": {
        "C_D": [5.57, 5.59],
        "C_L": [0.0104, 0.0110],
        "delta_p": [0.1172, 0.1176],
        "L_a": [0.0842, 0.0852],
    },
    "intervals_source": "Schaefer & Turek (1996), Table 'lower and upper bounds', test case 2D-1",
}


def inflow(x, y):
    return (4.0 * UMAX * y * (H - y) / H ** 2, 0.0 * y)


def zero(x, y):
    return (0.0 * x, 0.0 * x)


def build(refine):
    mesh, stats = channel_cylinder_mesh(
        0.0, L, H, XC, YC, R, b=0.1, h_box=0.2 / 16, h_far_x=0.12,
        radial_first=0.003, refine=refine)
    return mesh, stats


def recirculation_length(S, x):
    """Distance from the rear point (0.25, 0.2) to the zero of u(x, 0.2)."""
    xs = np.linspace(0.2501, 0.5, 250)
    uv, _ = S.probe(x, np.vstack([xs, np.full_like(xs, YC)]))
    u = uv[0]
    idx = np.where((u[:-1] < 0) & (u[1:] >= 0))[0]
    if len(idx) == 0:
        return None

    def f(xx):
        return S.probe(x, np.array([[xx], [YC]]))[0][0, 0]

    x0 = brentq(f, xs[idx[0]], xs[idx[0] + 1], xtol=1e-12)
    return float(x0 - (XC + R))


def profiles(S, x, n=81):
    out = {}
    for xl in (0.15, 0.25, 0.3, 0.5, 1.0):
        ys = np.linspace(0.0, H, n)
        keep = np.hypot(xl - XC, ys - YC) >= R - 1e-12
        ys = ys[keep]
        # points exactly on the cylinder (x=0.15/0.25, y=0.2) are on the wall: u=0
        uv, p = S.probe(x, np.vstack([np.full_like(ys, xl), ys]))
        out[f"x={xl}"] = {"x": xl, "y": ys.tolist(), "u": uv[0].tolist(),
                          "v": uv[1].tolist(), "p": p.tolist()}
    xs = np.concatenate([np.linspace(0.0, 0.15, 31), np.linspace(0.25, L, 196)])
    uv, p = S.probe(x, np.vstack([xs, np.full_like(xs, YC)]))
    out["centreline_y=0.2"] = {"y": YC, "x": xs.tolist(), "p": p.tolist(),
                               "u": uv[0].tolist(), "v": uv[1].tolist()}
    return out


def main():
    t_all = time.time()
    levels = []
    finest = None
    for ref in LEVELS:
        t0 = time.time()
        mesh, mstats = build(ref)
        S = NavierStokesSolver(mesh, {"inlet": inflow, "bottom": zero, "top": zero,
                                      "cylinder": zero})
        x, info = S.solve(NU, verbose=True)
        fx, fy = S.force(x, NU)
        _, p = S.probe(x, np.array([[XC - R, XC + R], [YC, YC]]))
        la = recirculation_length(S, x)
        rec = {
            "refine": ref,
            "mesh": {**mstats, **S.stats()},
            "newton": {k: info[k] for k in ("converged", "iterations", "factorisations")},
            "C_D": COEF * fx,
            "C_L": COEF * fy,
            "delta_p": float(p[0] - p[1]),
            "L_a": la,
            "time_s": time.time() - t0,
        }
        print(f"refine {ref}: {mstats['triangles']} triangles, {S.N} dofs, "
              f"C_D={rec['C_D']:.8f} C_L={rec['C_L']:.8f} dp={rec['delta_p']:.8f} "
              f"L_a={la:.6f} ({rec['time_s']:.1f} s)", flush=True)
        levels.append(rec)
        if ref == LEVELS[-1]:
            finest = rec
            prof = profiles(S, x)
        del S, x, mesh

    conv = {}
    for q in ("C_D", "C_L", "delta_p", "L_a"):
        vals = [lv[q] for lv in levels]
        r = richardson(vals, refine=[lv["refine"] for lv in levels])
        conv[q] = {"refine": [lv["refine"] for lv in levels], "values": vals, **r}
        pub = PUBLISHED.get(q)
        if pub is not None:
            conv[q]["finest_relative_deviation_from_published"] = abs(vals[-1] - pub) / abs(pub)

    checks = {
        "C_D_within_0.05pct_of_published":
            abs(finest["C_D"] - PUBLISHED["C_D"]) / PUBLISHED["C_D"] <= 5e-4,
        "delta_p_within_0.1pct_of_published":
            abs(finest["delta_p"] - PUBLISHED["delta_p"]) / PUBLISHED["delta_p"] <= 1e-3,
        "C_L_in_interval": PUBLISHED["intervals"]["C_L"][0] <= finest["C_L"] <= PUBLISHED["intervals"]["C_L"][1],
        "L_a_in_interval": PUBLISHED["intervals"]["L_a"][0] <= finest["L_a"] <= PUBLISHED["intervals"]["L_a"][1],
    }
    out = {
        "case": "Schaefer-Turek 2D-1 (steady, Re = 20)",
        "description": ("Steady incompressible Navier-Stokes around a cylinder, Taylor-Hood "
                        "P2/P1 on isoparametric triangles, Newton iteration; forces by the "
                        "volume-integral (residual) form."),
        "script": "schaefer_turek_2d1.py",
        "generated": run_date(),
        "package_versions": package_versions(),
        "parameters": {"domain": [[0.0, L], [0.0, H]], "cylinder_centre": [XC, YC],
                       "diameter": D, "rho": 1.0, "nu": NU, "U_max": UMAX, "U_mean": UBAR,
                       "Re": UBAR * D / NU,
                       "inflow": "u(0,y) = 4*0.3*y*(0.41-y)/0.41^2, v = 0",
                       "outflow": "do-nothing: nu du/dn - p n = 0",
                       "C_D_definition": "2 F_x / (rho U_mean^2 D)",
                       "delta_p_definition": "p(0.15,0.2) - p(0.25,0.2)",
                       "L_a_definition": "x_reattach - 0.25 where u(x,0.2) changes sign"},
        "results": {q: finest[q] for q in ("C_D", "C_L", "delta_p", "L_a")},
        "finest_mesh": finest["mesh"],
        "mesh_convergence": conv,
        "levels": levels,
        "published": PUBLISHED,
        "checks": checks,
        "profiles": prof,
        "run_time_s": time.time() - t_all,
    }
    with open(os.path.join(HERE, "schaefer_turek_2d1.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print(json.dumps({"results": out["results"], "checks": checks}, indent=1))
    print(f"total {out['run_time_s']:.1f} s")


if __name__ == "__main__":
    main()
