//! Modal analysis against a finite-difference linearization of the full nonlinear model, and
//! against the spectrum of a free-vibration run.

use nalgebra::DMatrix;
use spacearm::modes::{modes, modes_captured};
use spacearm::{Capture, Data, Model, dynamics, simulate};

/// A = ∂(θ̇, θ̈)/∂(θ, θ̇) at rest, by central differences of `forward` (friction, springs and all).
fn fd_state_matrix(model: &Model) -> DMatrix<f64> {
    let n = model.n();
    let mut d = Data::new(model);
    let h = 1e-7;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    let f = |d: &mut Data, y: &[f64]| {
        dynamics::forward_with_base(model, d, &y[..n], &y[n..]);
        let mut out = y[n..].to_vec();
        out.extend_from_slice(&d.acc);
        out
    };
    for j in 0..2 * n {
        let mut yp: Vec<f64> = rest.iter().copied().chain(vec![0.0; n]).collect();
        let mut ym = yp.clone();
        yp[j] += h;
        ym[j] -= h;
        let (fp, fm) = (f(&mut d, &yp), f(&mut d, &ym));
        for i in 0..2 * n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    a
}

#[test]
fn modes_match_the_linearized_nonlinear_model() {
    let mut m = Model::paper_arm(1.0);
    m.joints[1].rest_angle = 0.4;
    for model in [m.clone(), {
        let mut c = m.clone();
        c.captures = vec![Capture {
            time: 0.0,
            mass: 1.0,
            inertia: 0.01,
            offset: 0.02,
            velocity: None,
            angular_velocity: 0.0,
        }];
        c
    }] {
        let computed = if model.captures.is_empty() {
            modes(&model)
        } else {
            let mut attached = model.clone();
            let last = attached.links.len() - 1;
            attached.links[last] =
                spacearm::capture::attach(&attached.links[last], &model.captures[0]);
            assert_eq!(modes_captured(&model).unwrap(), modes(&attached));
            attached.captures.clear();
            let a = fd_state_matrix(&attached);
            check(&a, &modes(&attached));
            continue;
        };
        check(&fd_state_matrix(&model), &computed);
    }

    fn check(a: &DMatrix<f64>, computed: &[spacearm::modes::Mode]) {
        let mut lam: Vec<_> = a
            .complex_eigenvalues()
            .iter()
            .copied()
            .filter(|z| z.im > 0.0)
            .collect();
        lam.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
        assert_eq!(lam.len(), computed.len(), "all modes underdamped: {lam:?}");
        for (z, m) in lam.iter().zip(computed) {
            let fd_damped = z.im / (2.0 * std::f64::consts::PI);
            let fd_zeta = -z.re / z.norm();
            let fd_undamped = z.norm() / (2.0 * std::f64::consts::PI);
            // central differences at h = 1e-7: ~1e-7 relative error in A
            assert!(
                (fd_damped - m.damped_frequency_hz).abs() < 1e-5 * fd_damped,
                "{fd_damped} vs {m:?}"
            );
            assert!(
                (fd_zeta - m.damping_ratio).abs() < 1e-5,
                "{fd_zeta} vs {m:?}"
            );
            // |λ| = ω_n only for proportional damping; the paper's C ∝ I is not proportional to M,
            // so compare loosely
            assert!(
                (fd_undamped - m.frequency_hz).abs() < 0.05 * m.frequency_hz,
                "{fd_undamped} vs {m:?}"
            );
        }
    }
}

#[test]
fn free_vibration_spectrum_peaks_at_the_first_damped_mode() {
    // a small initial rate keeps the motion linear; viscous friction keeps it linear too
    let mut model = Model::paper_arm(8.0);
    for j in &mut model.joints {
        j.friction = spacearm::Friction::ViscousCoulomb {
            viscous: 0.5,
            coulomb: 0.0,
            smoothing: 1e-3,
        };
    }
    model.initial_rates = vec![0.01, -0.003];
    let first = modes(&model)[0].clone();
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
