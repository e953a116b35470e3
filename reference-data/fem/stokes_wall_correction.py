"""Stokes drag of a cylinder (disc) centred between two parallel walls.

What it computes
    The wall-correction coefficient K = F / (mu U) (force per unit depth,
    dimensionless) for a disc of diameter d translating at speed U along the
    centreline of a channel of width W, for confinements
    d/W = 0.1, 0.2, ..., 0.7, on three mesh levels, with a channel-length
    check, and compares it with Faxen's series.  Writes
    stokes_wall_correction.json.

Equations
    Stokes flow  -mu Laplace u + grad p = 0,  div u = 0, solved in the disc's
    frame: the disc is fixed, the walls slide at U, the inflow is uniform U
    (i.e. the fluid is at rest far from the disc in the frame of the walls)
    and the outflow is do-nothing.  For Stokes flow this is the same problem
    as the disc moving at U between fixed walls with the fluid at rest at
    infinity.  Units: lengths in d, velocity in U, viscosity mu = 1, so the
    computed force is K.  Taylor-Hood P2/P1 on isoparametric triangles,
    force by the residual (volume-integral) form, one direct LU solve.

    Faxen (1946) series (as quoted by Happel & Brenner, "Low Reynolds number
    hydrodynamics", 1965), with k = a/l = d/W (a radius, l half-width):
        K = 4 pi / [ ln(1/k) - 0.9157 + 1.7244 k^2 - 1.7302 k^4
                     + 2.4056 k^6 - 4.5913 k^8 ]
    an expansion for small k (accurate to a few 1e-4 up to k ~ 0.4; it is
    reported for all k for comparison only).

Meshes
    Levels refine = 1, 2, 3 of the block-structured mesh of fem_common
    (same family as settling_terminal.py).

Run time
    1-3 minutes on one core (69 s in the fresh run.sh of 2026-12-13).

How to rerun
    bash run.sh            or, in the venv:   python stokes_wall_correction.py
"""

import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fem_common import NavierStokesSolver, package_versions, richardson, run_date  # noqa: E402
from settling_terminal import mesh_for  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
RATIOS = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
LEVELS = [int(s) for s in os.environ.get("STOKES_LEVELS", "1,2,3").split(",")]


def faxen(k):
    return 4 * np.pi / (np.log(1 / k) - 0.9157 + 1.7244 * k ** 2 - 1.7302 * k ** 4
                        + 2.4056 * k ** 6 - 4.5913 * k ** 8)


def lengths(w):
    return max(2.0 * w, 6.0), max(2.0 * w, 6.0)


def K_of(w, refine, lu, ld):
    mesh, mstats = mesh_for(w, refine, lu, ld)
    one = lambda x, y: (1.0 + 0.0 * x, 0.0 * x)      # noqa: E731
    zero = lambda x, y: (0.0 * x, 0.0 * x)           # noqa: E731
    S = NavierStokesSolver(mesh, {"inlet": one, "bottom": one, "top": one, "cylinder": zero})
    x = S.stokes(1.0)
    fx, fy = S.force(x, 1.0)
    return fx, fy, {**mstats, **S.stats()}


def main():
    t_all = time.time()
    cases = []
    for k in RATIOS:
        w = 1.0 / k
        lu, ld = lengths(w)
        vals, meshes = [], []
        for ref in LEVELS:
            t0 = time.time()
            fx, fy, ms = K_of(w, ref, lu, ld)
            vals.append(fx)
            meshes.append({"refine": ref, **ms, "K": fx, "lift": fy, "time_s": time.time() - t0})
            print(f"d/W={k}: refine {ref}: K = {fx:.8f} (lift {fy:.1e}) {ms['total_dofs']} dofs "
                  f"{time.time() - t0:.1f} s", flush=True)
        mid = LEVELS[-2]
        k_long, _, _ = K_of(w, mid, 2 * lu, 2 * ld)
        k_mid = vals[-2]
        rc = richardson(vals, refine=LEVELS)
        fx_ser = faxen(k)
        cases.append({
            "d_over_W": k,
            "W_over_d": w,
            "K": vals[-1],
            "K_faxen_series": float(fx_ser),
            "relative_difference_to_faxen": float((vals[-1] - fx_ser) / fx_ser),
            "upstream_length_over_d": lu,
            "downstream_length_over_d": ld,
            "mesh_convergence": {"refine": LEVELS, "K": vals, **rc},
            "length_check": {"refine": mid, "lengths_over_d": [[lu, ld], [2 * lu, 2 * ld]],
                             "K": [k_mid, k_long],
                             "relative_change": abs(k_long - k_mid) / abs(k_mid)},
            "levels": meshes,
        })
    out = {
        "case": "Stokes drag of a disc centred between two parallel walls (2D)",
        "script": "stokes_wall_correction.py",
        "generated": run_date(),
        "package_versions": package_versions(),
        "definition": ("K = F/(mu U): drag per unit depth divided by dynamic viscosity and speed; "
                       "disc frame (disc fixed, walls and far field moving at U), equivalent for "
                       "Stokes flow to the disc moving at U between fixed walls with the fluid at "
                       "rest at infinity"),
        "method": "Stokes, Taylor-Hood P2/P1 on isoparametric triangles, residual (volume) force",
        "faxen_series": {
            "formula": ("K = 4 pi / (ln(1/k) - 0.9157 + 1.7244 k^2 - 1.7302 k^4 + 2.4056 k^6 "
                        "- 4.5913 k^8), k = d/W"),
            "source": ("Faxen, H. (1946), Proc. R. Swedish Inst. Eng. Res. 187, as quoted in "
                       "Happel, J. & Brenner, H. (1965) Low Reynolds Number Hydrodynamics; "
                       "coefficients written from that citation, not re-derived here"),
            "validity": "small-k expansion; compare for k <= 0.4",
        },
        "cases": cases,
        "run_time_s": time.time() - t_all,
    }
    with open(os.path.join(HERE, "stokes_wall_correction.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    for c in cases:
        print(f"d/W = {c['d_over_W']}: K = {c['K']:.6f}  Faxen {c['K_faxen_series']:.6f} "
              f"({100 * c['relative_difference_to_faxen']:+.4f} %)  mesh err "
              f"{c['mesh_convergence']['relative_error_estimate']:.1e}  length change "
              f"{c['length_check']['relative_change']:.1e}")
    print(f"total {out['run_time_s']:.1f} s")


if __name__ == "__main__":
    main()
