//! One right-hand-side evaluation, `spacearm::forward`, at a mid-motion state.
//!
//! Both arms sit on a base that rotates (ω_z = A cos 2πft with A = 0.5 rad/s, f = 1 Hz, as in
//! Excitation 3, evaluated at t = 0.37 s where θ₀, ω_z and α_z are all non-zero) and accelerates
//! (a_W = (0.3, −0.2) m/s²), with an ender force and moment acting and every joint moving, so
//! every stage of `forward` does its full work (both RNEA passes, friction tanh, load torque).
//!
//! - N = 2: the paper's arm (`Model::paper_arm`) with the paper's friction (eq. 14).
//! - N = 6: links of 0.1–0.3 m, 0.5–3 kg from a fixed pseudo-random sequence, stiffness
//!   100–400 N·m/rad and the paper's friction law scaled, written as a scenario file and
//!   validated by `scenario::load_str`.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use spacearm::{BaseRotation, Data, LoadPulse, Model, PulseShape, forward};

/// `model` on the base rotation of Excitation 3 with a constant base acceleration (world frame,
/// m/s²), and an ender pulse (N, N·m, world frame) acting on [0, 1) s; through the builder, so
/// the variant is validated.
fn moving_base(model: &Model) -> Model {
    model
        .to_builder()
        .rotation(BaseRotation {
            rate_amplitude: 0.5,
            frequency: 1.0,
            phase: 0.0,
        })
        .acceleration([0.3, -0.2])
        .load(LoadPulse {
            start: 0.0,
            duration: 1.0,
            force: [20.0, -10.0],
            moment: 0.5,
            shape: PulseShape::Rectangle,
        })
        .build()
        .expect("a valid variant")
}

/// A 6-link arm from a fixed linear congruential sequence (no RNG crate; the same every run).
fn six_link_arm() -> Model {
    let mut x: u64 = 0x5eed_2026;
    let mut uniform = |lo: f64, hi: f64| {
        // Knuth's MMIX LCG; the top 53 bits as a fraction in [0, 1)
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut toml = String::from("duration = 6.0\noutput_rate = 1000.0\n");
    for _ in 0..6 {
        let l = uniform(0.1, 0.3);
        let m = uniform(0.5, 3.0);
        // a rod-like link with a mass centre near its middle
        let c = l * uniform(0.4, 0.6);
        let inertia = m * l * l / 12.0 * uniform(0.8, 1.5);
        writeln!(
            toml,
            "[[link]]\nlength = {l}\ncom = {c}\nmass = {m}\ninertia = {inertia}"
        )
        .unwrap();
    }
    for _ in 0..6 {
        let k = uniform(100.0, 400.0);
        let s = uniform(0.5, 1.5);
        writeln!(
            toml,
            "[[joint]]\nstiffness = {k}\n[joint.friction]\nmodel = \"stribeck-tanh\"\n\
             viscous = {}\ncoulomb = {}\nstribeck = {}\n",
            1.5 * s,
            0.2 * s,
            0.2 * s
        )
        .unwrap();
    }
    spacearm::scenario::load_str(&toml, "six-link.toml").expect("valid 6-link scenario")
}

/// A mid-motion state of an N-link arm: angles ±0.3 rad, rates ±2 rad/s.
fn mid_motion(n: usize) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n)
        .map(|i| 0.3 * ((i as f64) * 1.7 + 0.4).sin())
        .collect();
    let v = (0..n)
        .map(|i| 2.0 * ((i as f64) * 0.9 + 1.1).cos())
        .collect();
    (q, v)
}

fn bench_forward(c: &mut Criterion, name: &str, model: Model) {
    let model = moving_base(&model);
    let n = model.n();
    let (q, v) = mid_motion(n);
    let mut d = Data::new(&model);
    // forward reads the ender pulse of the model at d.t (stage 1)
    let t = 0.37;
    d.t = t;
    d.q.copy_from_slice(&q);
    d.v.copy_from_slice(&v);
    forward(&model, &mut d).expect("a finite state");
    let b = d.base;
    assert!(b.angle != 0.0 && b.rate != 0.0 && b.alpha != 0.0);
    assert!(d.tau_base.iter().all(|x| *x != 0.0) && d.tau_load.iter().all(|x| *x != 0.0));
    // the state stays in `d` (the simulator's copy of it into `d` per evaluation is measured by
    // the simulation benchmarks)
    c.bench_function(name, |bch| {
        bch.iter(|| {
            let ok = forward(black_box(&model), black_box(&mut d));
            black_box((ok.is_ok(), d.a[n - 1]))
        })
    });
}

fn rhs(c: &mut Criterion) {
    bench_forward(c, "forward/N=2 paper arm", Model::paper_arm(6.0));
    bench_forward(c, "forward/N=6", six_link_arm());
}

criterion_group!(benches, rhs);
criterion_main!(benches);
