//! Modal analysis against an independent dense eigensolver (faer) of the same state matrix,
//! built here from finite differences of the nonlinear dynamics, on arms with every friction
//! law, 2–6 links, proportional and non-proportional damping and overdamped modes; and against
//! the spectrum of a free-vibration run.

mod common;

use common::arms::{self, LAWS, LinkSpec, Rng};
use nalgebra::{Complex, DMatrix};
use spacearm::linearize::{Attached, Linearization};
use spacearm::modes::{ModalAnalysis, modal_analysis, modes, modes_captured};
use spacearm::{Data, Model, dynamics, simulate};

/// A = ∂(θ̇, θ̈)/∂(θ, θ̇) at rest, by central differences of the nonlinear forward dynamics.
fn fd_state_matrix(model: &Model) -> DMatrix<f64> {
    let n = model.n();
    let mut d = Data::new(model);
    let h = 1e-7;
    let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    let mut f = |y: &[f64]| {
        d.q.copy_from_slice(&y[..n]);
        d.v.copy_from_slice(&y[n..]);
        dynamics::forward_with_base(model, &mut d).unwrap();
        let mut out = y[n..].to_vec();
        out.extend_from_slice(&d.a);
        out
    };
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for j in 0..2 * n {
        let mut yp: Vec<f64> = rest.iter().copied().chain(vec![0.0; n]).collect();
        let mut ym = yp.clone();
        yp[j] += h;
        ym[j] -= h;
        let (fp, fm) = (f(&yp), f(&ym));
        for i in 0..2 * n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    a
}

/// The eigenvalues of `a` by faer (its own Hessenberg QR), sorted by |λ|.
fn faer_eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let mut ev: Vec<Complex<f64>> = m
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|z| Complex::new(z.re, z.im))
        .collect();
    ev.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(y.im.total_cmp(&x.im)));
    ev
}

/// Every property the analysis promises, against faer's eigenvalues of an independent A.
fn check(analysis: &ModalAnalysis, a_independent: &DMatrix<f64>, what: &str) {
    let reference = faer_eigenvalues(a_independent);
    let scale = reference.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert_eq!(analysis.poles.len(), reference.len(), "{what}");
    // every pole is an eigenvalue of A and every eigenvalue a pole (finite-difference A: ~1e-7)
    for (p, r) in analysis.poles.iter().zip(&reference) {
        let nearest = reference
            .iter()
            .map(|z| (z - p).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-6 * scale,
            "{what}: pole {p} not an eigenvalue ({r})"
        );
    }
    for r in &reference {
        let nearest = analysis
            .poles
            .iter()
            .map(|z| (z - r).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6 * scale, "{what}: eigenvalue {r} is no pole");
    }
    // sorted by |λ|
    for w in analysis.poles.windows(2) {
        assert!(
            w[0].norm() <= w[1].norm() * (1.0 + 1e-12),
            "{what}: poles not sorted"
        );
    }
    // the modes use every pole exactly once, two each
    let mut used: Vec<Complex<f64>> = analysis.modes.iter().flat_map(|m| m.poles).collect();
    let mut all = analysis.poles.clone();
    let key =
        |a: &Complex<f64>, b: &Complex<f64>| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im));
    used.sort_by(key);
    all.sort_by(key);
    assert_eq!(used, all, "{what}: poles and modes' poles differ");
    for m in &analysis.modes {
        let [p, q] = m.poles;
        let two_pi = 2.0 * std::f64::consts::PI;
        assert!(
            m.damped_frequency_hz <= p.norm() / two_pi * (1.0 + 1e-12),
            "{what}: {m:?}"
        );
        if p.im != 0.0 {
            assert_eq!(q, p.conj(), "{what}: {m:?}");
            assert!((m.damping_ratio - (-p.re / p.norm())).abs() < 1e-12);
            assert!(m.damping_ratio < 1.0);
        } else {
            assert_eq!((p.im, q.im), (0.0, 0.0));
            assert_eq!(m.damped_frequency_hz, 0.0);
            let zeta = (p.re.abs() + q.re.abs()) / (2.0 * (p.re * q.re).sqrt());
            assert!(
                (m.damping_ratio - zeta).abs() < 1e-12 * zeta,
                "{what}: {m:?}"
            );
            assert!(
                m.damping_ratio >= 1.0,
                "{what}: two real poles, ζ < 1: {m:?}"
            );
        }
    }
}

fn random_links(seed: u64, n: usize, law: &str) -> Vec<LinkSpec> {
    let mut rng = Rng(seed);
    (0..n).map(|_| arms::random_link(&mut rng, law)).collect()
}

#[test]
fn poles_are_the_eigenvalues_of_a_for_every_law_and_two_to_six_links() {
    for (l, law) in LAWS.iter().enumerate() {
        for n in 2..=6 {
            let model = arms::model(&random_links(100 + 10 * l as u64 + n as u64, n, law), "");
            let analysis = modal_analysis(&model, Linearization::Tangent, Attached::Bare).unwrap();
            check(
                &analysis,
                &fd_state_matrix(&model),
                &format!("{law}, N = {n}"),
            );
        }
    }
}

#[test]
fn equivalent_and_viscous_rules_are_the_eigenvalues_of_their_viscous_arms() {
    // the rule replaces each law by a viscous coefficient c: the same A as an arm with
    // viscous-coulomb(c, 0) joints, linearized by finite differences
    for (l, law) in LAWS.iter().enumerate().skip(1) {
        for rule in [
            Linearization::Viscous,
            Linearization::Equivalent { amplitude: 0.2 },
        ] {
            let links = random_links(300 + l as u64, 4, law);
            let model = arms::model(&links, "");
            let analysis = modal_analysis(&model, rule, Attached::Bare).unwrap();
            let swapped: Vec<LinkSpec> = links
                .iter()
                .zip(&model.joints)
                .map(|(s, j)| LinkSpec {
                    friction: arms::viscous(rule.damping(&j.friction)),
                    ..*s_clone(s)
                })
                .collect();
            let viscous = arms::model(&swapped, "");
            check(
                &analysis,
                &fd_state_matrix(&viscous),
                &format!("{law}, {rule:?}"),
            );
        }
    }
    fn s_clone(s: &LinkSpec) -> Box<LinkSpec> {
        Box::new(LinkSpec {
            friction: s.friction.clone(),
            ..*s
        })
    }
}

#[test]
fn proportional_damping_pairs_exactly_and_overdamped_modes_report_zeta_above_one() {
    // C = βK (each joint's viscous coefficient β kᵢ): every mode is damped alone, with
    // ζ = βω/2; β large enough that the higher modes are overdamped
    for n in [2, 3, 5] {
        let mut links = random_links(500 + n as u64, n, LAWS[0]);
        // β = 3/ω_max: the highest mode has ζ = 1.5
        let top = modes(&arms::model(&links, ""))
            .unwrap()
            .last()
            .unwrap()
            .frequency_hz;
        let beta = 3.0 / (2.0 * std::f64::consts::PI * top);
        for l in &mut links {
            l.friction = arms::viscous(beta * l.stiffness);
        }
        let model = arms::model(&links, "");
        let analysis = modal_analysis(&model, Linearization::Tangent, Attached::Bare).unwrap();
        check(
            &analysis,
            &fd_state_matrix(&model),
            &format!("proportional, N = {n}"),
        );
        let mut overdamped = 0;
        for m in &analysis.modes {
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let zeta = beta * w / 2.0;
            assert!(
                (m.damping_ratio - zeta).abs() < 1e-9 * zeta,
                "N = {n}: ζ = {} vs βω/2 = {zeta}",
                m.damping_ratio
            );
            // |λ| = ω for a complex pair, λ₁λ₂ = ω² for a real one
            let [p, q] = m.poles;
            assert!(((p * q).norm().sqrt() - w).abs() < 1e-9 * w);
            if zeta > 1.0 {
                overdamped += 1;
                assert_eq!(m.damped_frequency_hz, 0.0);
            } else {
                let fd = m.frequency_hz * (1.0 - zeta * zeta).sqrt();
                assert!((m.damped_frequency_hz - fd).abs() < 1e-9 * fd);
            }
        }
        assert!(overdamped >= 1, "N = {n}: no overdamped mode to test");
    }
}

#[test]
fn coulomb_friction_is_overdamped_by_its_tangent_and_rings_by_its_describing_function() {
    // the arm: viscous-coulomb with F_c = 0.5, v_ε = 1e-3 — the tangent 500 N·m·s/rad
    // overdamps every mode (ζ ≫ 1, never clamped); at 1 rad/s the describing function gives
    // 0.3 + 2/π ≈ 0.94 N·m·s/rad and lightly damped modes
    let text = "duration = 1.0\noutput_rate = 1000.0\n\
                [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.3, coulomb = 0.5, smoothing = 1e-3 }\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.3, coulomb = 0.5, smoothing = 1e-3 }\n";
    let model = spacearm::scenario::load_str(text, "coulomb.toml").unwrap();
    let tangent = modal_analysis(&model, Linearization::Tangent, Attached::Bare).unwrap();
    check(&tangent, &fd_state_matrix(&model), "coulomb, tangent");
    assert!(
        tangent
            .modes
            .iter()
            .all(|m| m.damping_ratio > 2.0 && m.damped_frequency_hz == 0.0)
    );
    let eq = modal_analysis(
        &model,
        Linearization::Equivalent { amplitude: 1.0 },
        Attached::Bare,
    )
    .unwrap();
    assert!(eq.modes[0].damping_ratio < 0.1, "{:?}", eq.modes[0]);
    for m in &eq.modes {
        assert!(
            m.damping_ratio < 0.5 && m.damped_frequency_hz > 0.95 * m.frequency_hz,
            "{m:?}"
        );
    }
}

#[test]
fn captured_modes_are_the_modes_of_the_arm_with_the_target_merged() {
    let capture = "[[capture]]\ntime = 0.0\nmass = 1.0\ninertia = 0.01\noffset = 0.02\n";
    let links = random_links(77, 3, LAWS[1]);
    let model = arms::model(&links, capture);
    let captured = modes_captured(&model).unwrap().unwrap();
    let mut bodies = model.links.clone();
    let last = bodies.len() - 1;
    bodies[last] = spacearm::dynamics::attach(&bodies[last], &model.captures[0]);
    let merged = Model::builder(model.duration, model.output_rate)
        .arm(&bodies, &model.joints)
        .build()
        .unwrap();
    assert_eq!(captured, modes(&merged).unwrap());
    let analysis = modal_analysis(&model, Linearization::Tangent, Attached::Captured).unwrap();
    check(&analysis, &fd_state_matrix(&merged), "captured");
    assert!(modes_captured(&arms::model(&links, "")).unwrap().is_none());
}

#[test]
fn free_vibration_spectrum_peaks_at_the_first_damped_mode() {
    // a small initial rate keeps the motion linear; viscous friction keeps it linear too
    let text = "duration = 8.0\noutput_rate = 1000.0\n\
                [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.5 }\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.5 }\n\
                [initial]\nrates = [0.01, -0.003]\n";
    let model = spacearm::scenario::load_str(text, "free.toml").unwrap();
    let first = modes(&model).unwrap()[0].clone();
    let s = simulate(&model).unwrap();
    let y = s.trajectory.column("ender_dy").unwrap();
    let fs = model.output_rate;
    // naive DFT magnitude on a 0.01 Hz grid from 1 to 10 Hz
    let (mut best_f, mut best_a) = (0.0, 0.0);
    for k in 100..1000 {
        let f = k as f64 * 0.01;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, &x) in y.iter().enumerate() {
            let ph = 2.0 * std::f64::consts::PI * f * i as f64 / fs;
            re += x * ph.cos();
            im -= x * ph.sin();
        }
        let a = re.hypot(im);
        if a > best_a {
            best_a = a;
            best_f = f;
        }
    }
    // frequency resolution of an 8 s record: 1/8 Hz
    assert!(
        (best_f - first.damped_frequency_hz).abs() < 0.125,
        "peak {best_f} Hz vs mode {first:?}"
    );
}
