//! The committed FEM references parse, are mesh-converged to better than the
//! tolerances the LBM checks use against them, and (Schäfer–Turek) agree with
//! the published values.

use validation::fem::{
    load_schaefer_turek, load_schaefer_turek_2d2, load_settling, load_stokes_wall_correction, reference_dir,
};

/// The LBM check on C_D is ±0.01 on 5.58, so the FEM reference must be good to 0.1 %.
const CD_FEM_TOL: f64 = 1e-3;
/// The LBM check on terminal velocities is 2 %, so the FEM reference must be good to 0.5 %.
const UT_FEM_TOL: f64 = 5e-3;

fn inside(v: f64, iv: [f64; 2]) -> bool {
    iv[0] <= v && v <= iv[1]
}

#[test]
fn schaefer_turek_parses_converges_and_matches_published() {
    let st = load_schaefer_turek(&reference_dir()).expect("schaefer_turek_2d1.json");
    assert!(!st.package_versions.is_empty());
    assert!(st.finest_mesh.total_dofs > 0);

    let cd = st.convergence("C_D").unwrap();
    assert!(cd.converged_to(CD_FEM_TOL), "C_D mesh error {:?} exceeds {CD_FEM_TOL}", cd.relative_error_estimate);
    for q in ["C_L", "delta_p", "L_a"] {
        let c = st.convergence(q).unwrap();
        assert!(c.values.len() >= 3, "{q}: fewer than three mesh levels");
        assert!(c.relative_error_estimate.is_some(), "{q}: no error estimate");
    }

    let r = &st.results;
    let iv = &st.published.intervals;
    assert!(inside(r.c_d, iv["C_D"]), "C_D = {}", r.c_d);
    assert!(inside(r.c_l, iv["C_L"]), "C_L = {}", r.c_l);
    assert!(inside(r.delta_p, iv["delta_p"]), "delta_p = {}", r.delta_p);
    assert!(inside(r.l_a, iv["L_a"]), "L_a = {}", r.l_a);
    // Against the brief's fixed intervals too (not only those in the file).
    assert!(inside(r.c_d, [5.57, 5.59]));
    assert!(inside(r.c_l, [0.0104, 0.0110]));
    assert!(inside(r.delta_p, [0.1172, 0.1176]));
    assert!(inside(r.l_a, [0.0842, 0.0852]));
    // Verification of the FEM itself: C_D within 0.05 %, delta_p within 0.1 % of FeatFlow.
    assert!((r.c_d - 5.57953523384).abs() / 5.57953523384 <= 5e-4);
    assert!((r.delta_p - 0.11752016697).abs() / 0.11752016697 <= 1e-3);

    for key in ["x=0.15", "x=0.25", "x=0.3", "x=0.5", "x=1.0", "centreline_y=0.2"] {
        let p = st.profiles.get(key).unwrap_or_else(|| panic!("profile {key}"));
        assert!(p.u.len() >= 41 && p.u.len() == p.v.len() && p.u.len() == p.p.len());
    }
}

#[test]
fn settling_terminal_velocities_parse_and_converge() {
    let s = load_settling(&reference_dir()).expect("settling_terminal.json");
    assert!(!s.cases.is_empty());
    let mut converged = 0;
    for c in &s.cases {
        if !c.converged {
            continue;
        }
        converged += 1;
        let ut = c.u_t.expect("converged case has U_t");
        assert!(ut > 0.0);
        assert!(
            c.mesh_convergence.converged_to(UT_FEM_TOL),
            "{}: U_t mesh error {:?} exceeds {UT_FEM_TOL}",
            c.name,
            c.mesh_convergence.relative_error_estimate
        );
        let change = c.length_check.relative_change.expect("length check done");
        assert!(change <= UT_FEM_TOL, "{}: U_t moves {change} with channel length", c.name);
        // F(U_t) equals the submerged weight: the drag curve brackets it.
        let f = &c.drag_curve.f;
        assert!(f.len() >= 3);
        let (fmin, fmax) = f.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(fmin < c.weight_per_depth && c.weight_per_depth < fmax);
        let re = ut * c.diameter_m / c.nu_m2_s;
        assert!((re - c.re_t.unwrap()).abs() <= 1e-9 * re);
    }
    assert!(converged >= 9, "only {converged} settling cases converged");

    // The cases the harness asks for are all there.
    for nu in [1.83e-4, 9.33e-5, 6.33e-5] {
        s.terminal_velocity(0.018, 0.012, 2000.0, nu).unwrap();
        s.terminal_velocity(0.048, 0.012, 2000.0, nu).unwrap();
    }
    s.terminal_velocity(0.100, 0.012, 2500.0, 5e-4).unwrap();
    let wd4 = s.cases.iter().filter(|c| c.group == "wd4_channel" && c.converged).count();
    assert!(wd4 >= 5, "W/D = 4 sweep has only {wd4} converged viscosities");
    assert!(s.terminal_velocity(0.5, 0.012, 2000.0, 1e-3).is_err());
}

#[test]
fn stokes_wall_correction_parses_converges_and_tracks_faxen() {
    let s = load_stokes_wall_correction(&reference_dir()).expect("stokes_wall_correction.json");
    assert_eq!(s.cases.len(), 7);
    let mut last = 0.0;
    for c in &s.cases {
        assert!(c.mesh_convergence.converged_to(1e-3), "d/W = {}", c.d_over_w);
        assert!(c.k > last, "K must grow with confinement");
        last = c.k;
        if c.d_over_w <= 0.3 + 1e-12 {
            // Faxén's series is accurate for small confinement.
            assert!(c.relative_difference_to_faxen.abs() < 1e-3, "d/W = {}", c.d_over_w);
        }
    }
    let k25 = s.k(0.25).unwrap();
    assert!(k25 > s.k(0.2).unwrap() && k25 < s.k(0.3).unwrap());
    assert!(s.k(0.05).is_none());
}

/// The 2D-2 reference: every run periodic over its window, the finest run the refine-2
/// one, and its uncertainty (the larger change under mesh refinement and Δt halving)
/// within what the FEM was measured to resolve on 2026-12-14: St to 0.5 %, the force
/// extrema to 3 %. (The LBM checks against it use the larger of this and the
/// benchmark's interval half-widths.)
#[test]
fn schaefer_turek_2d2_parses_is_periodic_and_resolved() {
    let st = load_schaefer_turek_2d2(&reference_dir()).expect("schaefer_turek_2d2.json");
    assert!(!st.package_versions.is_empty());
    assert_eq!(st.runs.len(), 3, "refine 1 dt, refine 1 dt/2, refine 2 dt/2");
    for r in &st.runs {
        let s = &r.shedding;
        assert!(s.periods >= 3, "{}: {} periods in the window", r.run, s.periods);
        assert!(s.amplitude_drift <= 0.01, "{}: amplitude drift {}", r.run, s.amplitude_drift);
        assert!(s.cl_max > 0.5 && s.cl_min < -0.5 && s.cd_max > 3.0, "{}: no shedding", r.run);
    }
    let finest = st.runs.last().unwrap();
    assert_eq!(finest.refine, 2);
    assert_eq!(finest.shedding.cl_max, st.results.cl_max);
    for (name, u, value, rel) in [
        ("C_D,max", st.uncertainty(|s| s.cd_max), st.results.cd_max, 0.03),
        ("C_L,max", st.uncertainty(|s| s.cl_max), st.results.cl_max, 0.03),
        ("C_L,min", st.uncertainty(|s| s.cl_min), st.results.cl_min, 0.03),
        ("St", st.uncertainty(|s| s.st), st.results.st, 0.005),
    ] {
        let u = u.expect("three runs");
        assert!(u <= rel * value.abs(), "{name}: FEM uncertainty {u} above {rel} of {value}");
    }
}
