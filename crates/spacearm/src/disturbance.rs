//! Random base disturbances (Excitations 4 and 5 of the paper): stationary noise with a given
//! one-sided power spectral density, added to one channel of the prescribed base motion.
//!
//! ## Synthesis: the spectral representation method
//!
//! ```text
//! x(t) = Σ_k A_k cos(2π f_k t + φ_k),      k = 0 … K−1
//! f_k  = f_lo + (k + ½)·Δf                 (the midpoints of K equal bins tiling [f_lo, f_hi])
//! A_k  = s·sqrt(2·S(f_k)·Δf)               (S: the one-sided PSD, unit²/Hz)
//! s    = rms / sqrt(Σ_k S(f_k)·Δf)         (so that sqrt(Σ_k A_k²/2) = rms exactly)
//! φ_k  = 2π·(u_k >> 11)·2⁻⁵³               (u_k: the k-th `next_u64` of ChaCha8Rng::seed_from_u64(seed))
//! ```
//!
//! Everything is drawn once, in [`Disturbance::new`]: the realization is part of the validated
//! model, and no random number is drawn while integrating.
//!
//! ## Frequency resolution, period, component count
//!
//! Δf = (f_hi − f_lo)/K with K = ⌈(f_hi − f_lo)·2T⌉ for a run of duration T, so Δf ≤ 1/(2T): the
//! components' relative phases first realign after 1/Δf ≥ 2T, twice the run. K is capped at
//! [`MAX_COMPONENTS`]; when the cap binds, Δf = (f_hi − f_lo)/`MAX_COMPONENTS`, which is allowed only
//! while 1/Δf ≥ T (the realization still does not repeat within the run), otherwise
//! [`Disturbance::new`] refuses the band. The midpoint grid never contains f = 0, so there is no
//! DC component and the integral below is bounded (its slowest term has period ≥ 4T).
//!
//! ## Integral and derivative
//!
//! ```text
//! ∫₀ᵗ x dt = Σ_k A_k/(2π f_k)·(sin(2π f_k t + φ_k) − sin φ_k)      (zero at t = 0)
//! ẋ(t)     = −Σ_k A_k·2π f_k·sin(2π f_k t + φ_k)
//! ```
//!
//! ## Evaluation: exact sums, tabulated as piecewise Chebyshev series
//!
//! The exact sums ([`Disturbance::sample_exact`]) use the angle-addition recurrence: with
//! z = e^{2πi f₀ t} and w = e^{2πi Δf t} the k-th phasor is z·wᵏ, so one evaluation costs two
//! `sin_cos` and, per component, one complex product and three multiply-adds, in four
//! independent lanes (about 1.6 ns per component; rounding grows like k·ε, below 1e-12 relative
//! for K = 8192). That is too slow for the right-hand side (K = 160 costs 300 ns, more than the
//! rest of it), so [`Disturbance::new`] also tabulates the three sums on [0, T]:
//!
//! - [0, T] is cut into S equal segments of length L ≤ 2·[`CHEBYSHEV_REACH`]/(2π f_hi);
//! - on each, the exact sums are sampled at the 16 Chebyshev points and turned into the
//!   coefficients of a degree-15 Chebyshev series (one series each for ∫x, x and ẋ);
//! - [`Disturbance::sample`] evaluates the three series of the segment that holds t by Clenshaw's
//!   recurrence (about 23 ns, whatever K), and falls back to the exact sums outside [0, T].
//!
//! Error bound: a component a·cos(ωt + φ) on a segment of half-length h has Chebyshev coefficients
//! of magnitude 2a|J_n(ωh)|, so interpolation at 16 points errs by at most
//! 4a·Σ_{n≥16}|J_n(ωh)| ≈ 4a(ωh/2)¹⁶/16!, below 6.4e-16·a for ωh ≤ 1.4. Summed over components:
//! |error| ≤ 6.4e-16·Σ_k A_k (Σ A_k ω_k for ẋ, Σ A_k/ω_k for ∫x), plus the rounding of the exact
//! sums it was fitted to (the recurrence: at most about K·ε of the same sums) — machine
//! precision. The series join with jumps of that size only, so the base motion is smooth as far
//! as the integrator can tell. The table holds 48 numbers per segment; it is built only while
//! S ≤ [`MAX_SEGMENTS`] (T·f_hi ≤ about 14 600 Hz·s), else the exact sums are used. Building it
//! costs 48 FFTs (below).
//!
//! ## Building the table: one FFT per Chebyshev node
//!
//! The segments are L = 1/(M·Δf) long, with M the smallest 2^a 3^b 5^c such that
//! L ≤ 2·[`CHEBYSHEV_REACH`]/(2π f_hi). The i-th Chebyshev point of segment j is then
//! t = jL + τ_i (τ_i = L(1 + ξ_i)/2), and since Δf·L = 1/M,
//!
//! ```text
//! Σ_k C_k e^{iω_k t} = e^{2πi f₀ t} · Σ_k D_k e^{2πi kj/M},   D_k = C_k e^{2πi kΔf τ_i},  C_k = A_k e^{iφ_k}
//! ```
//!
//! an inverse DFT of size M over k (M > K, since M·Δf ≥ 2π f_hi/2.8 > f_hi − f_lo). The real
//! parts of the three such sums with weights 1, iω_k and −i/ω_k are x, ẋ and the raw ∫x at every
//! segment at once: 48 FFTs of size M ≈ 2.2·f_hi/Δf instead of 16·S·K exact evaluations (for a
//! 600 s run of 0–10 Hz: 13 500 segments, K = 8192, M = 18 432 — milliseconds instead of
//! seconds). The components, and so the realization and its PSD, are those above; only the
//! rounding differs (an FFT errs by about ε·log₂M of Σ_k A_k, the recurrence by up to K·ε). A
//! grid of one component (M could be far larger than S) takes the exact sums at the points, as
//! does a segment count above [`MAX_SEGMENTS`] (then no table at all).

use std::f64::consts::TAU;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::checks::{finite, non_negative, positive};
use crate::error::ModelError;

/// Most components in one disturbance (each costs about 1.6 ns per exact evaluation, so 16·S·K·1.6 ns
/// to build the table; evaluating the table does not depend on K).
pub const MAX_COMPONENTS: usize = 8192;

/// A `"peak"` spectrum is a Gaussian truncated at this many standard deviations from its centre
/// (it keeps all but 6e-5 of the Gaussian's power; the rms is rescaled to the truncated one).
pub const PEAK_SIGMAS: f64 = 4.0;

/// Independent lanes of the evaluation loop (components are padded to a multiple of it).
const LANES: usize = 4;

/// Coefficients of each Chebyshev series (degree 15).
const CHEBYSHEV_POINTS: usize = 16;

/// Largest ω·h (ω = 2π f_hi, h the half-length of a segment) of the Chebyshev table: the
/// interpolation error of a component is below 6.4e-16 of its amplitude (module docs).
pub const CHEBYSHEV_REACH: f64 = 1.4;

/// Most segments of the Chebyshev table (48 numbers each: 12.6 MB); beyond, exact sums are used.
pub const MAX_SEGMENTS: usize = 1 << 15;

/// The base-motion channel a disturbance adds to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// δω added to ω_z (rad/s); its integral adds to θ₀, its derivative to α_z.
    RotationRate,
    /// δa added to the x component of a_W (m/s², world frame); its integral adds to v_W.
    AccelerationX,
    /// δa added to the y component of a_W (m/s², world frame); its integral adds to v_W.
    AccelerationY,
    /// A force along world x on a free base's centre of mass (N).
    ForceX,
    /// A force along world y on a free base's centre of mass (N).
    ForceY,
    /// A torque about z on a free base (N·m).
    Torque,
}

impl Channel {
    /// Every channel, in the order of [`Channel::name`]'s documentation.
    pub const ALL: [Channel; 6] = [
        Channel::RotationRate,
        Channel::AccelerationX,
        Channel::AccelerationY,
        Channel::ForceX,
        Channel::ForceY,
        Channel::Torque,
    ];

    /// The channels of a prescribed base motion (kinematic: they add to ω_z or a_W).
    pub const PRESCRIBED: [Channel; 3] = [
        Channel::RotationRate,
        Channel::AccelerationX,
        Channel::AccelerationY,
    ];

    /// The channels of a free base (forces and a torque on the base body).
    pub const FREE: [Channel; 3] = [Channel::ForceX, Channel::ForceY, Channel::Torque];

    /// True for the channels of a free base ([`Channel::FREE`]).
    pub fn is_force(self) -> bool {
        Channel::FREE.contains(&self)
    }

    /// The channels a base takes: [`Channel::FREE`] for a free base, else
    /// [`Channel::PRESCRIBED`].
    pub fn of_base(free: bool) -> [Channel; 3] {
        if free {
            Channel::FREE
        } else {
            Channel::PRESCRIBED
        }
    }

    /// The unit of the channel's signal x(t).
    pub fn unit(self) -> &'static str {
        match self {
            Channel::RotationRate => "rad/s",
            Channel::AccelerationX | Channel::AccelerationY => "m/s²",
            Channel::ForceX | Channel::ForceY => "N",
            Channel::Torque => "N·m",
        }
    }

    /// The channel's name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Channel::RotationRate => "rotation_rate",
            Channel::AccelerationX => "acceleration_x",
            Channel::AccelerationY => "acceleration_y",
            Channel::ForceX => "force_x",
            Channel::ForceY => "force_y",
            Channel::Torque => "torque",
        }
    }

    /// The channel called `name` in a scenario file.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The shape of the one-sided power spectral density S(f).
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// S flat on [low, high] (Hz), 0 ≤ low < high.
    Band { low: f64, high: f64 },
    /// S(f) ∝ exp(−(f − centre)²/(2σ²)) with σ = bandwidth/2 (Hz), on
    /// [max(0, centre − 4σ), centre + 4σ].
    Peak { centre: f64, bandwidth: f64 },
    /// S piecewise linear through (`frequencies[i]`, `psd[i]`) (Hz, unit²/Hz), zero outside.
    Table {
        frequencies: Vec<f64>,
        psd: Vec<f64>,
    },
}

/// The spectrum shapes by name: one list ([`SpectrumKind::ALL`]) drives the scenario reader,
/// its "expected one of" message and the resolved scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumKind {
    /// `"band"`: [`Spectrum::Band`].
    Band,
    /// `"peak"`: [`Spectrum::Peak`].
    Peak,
    /// `"table"`: [`Spectrum::Table`].
    Table,
}

impl SpectrumKind {
    /// Every shape, in the order the scenario reader lists them.
    pub const ALL: [SpectrumKind; 3] =
        [SpectrumKind::Band, SpectrumKind::Peak, SpectrumKind::Table];

    /// The shape's name as written in scenario files (`spectrum = "…"`).
    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::Band => "band",
            SpectrumKind::Peak => "peak",
            SpectrumKind::Table => "table",
        }
    }

    /// The shape called `name` in a scenario file.
    pub fn from_name(name: &str) -> Option<SpectrumKind> {
        SpectrumKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The keys of the shape's parameters in `[[base.disturbance]]` (besides `rms`).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            SpectrumKind::Band => &["low", "high"],
            SpectrumKind::Peak => &["centre", "bandwidth"],
            SpectrumKind::Table => &["frequencies", "psd"],
        }
    }
}

impl Spectrum {
    /// The spectrum's shape.
    pub fn kind(&self) -> SpectrumKind {
        match self {
            Spectrum::Band { .. } => SpectrumKind::Band,
            Spectrum::Peak { .. } => SpectrumKind::Peak,
            Spectrum::Table { .. } => SpectrumKind::Table,
        }
    }

    /// The spectrum's name as written in scenario files.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Check the parameters; error keys are relative to the disturbance's table.
    fn validate(&self) -> Result<(), ModelError> {
        match self {
            Spectrum::Band { low, high } => {
                non_negative("low", *low)?;
                finite("high", *high)?;
                if high <= low {
                    return Err(ModelError::invalid(
                        "high",
                        format!("must be greater than `low` ({low} Hz), got {high}"),
                    ));
                }
            }
            Spectrum::Peak { centre, bandwidth } => {
                positive("centre", *centre)?;
                positive("bandwidth", *bandwidth)?;
            }
            Spectrum::Table { frequencies, psd } => {
                if frequencies.len() < 2 {
                    return Err(ModelError::invalid(
                        "frequencies",
                        format!("a table needs at least 2 points, got {}", frequencies.len()),
                    ));
                }
                if psd.len() != frequencies.len() {
                    return Err(ModelError::invalid(
                        "psd",
                        format!(
                            "has {} values but `frequencies` has {}; give one PSD value per frequency",
                            psd.len(),
                            frequencies.len()
                        ),
                    ));
                }
                for (i, &f) in frequencies.iter().enumerate() {
                    let key = format!("frequencies[{i}]");
                    non_negative(&key, f)?;
                    if i > 0 && f <= frequencies[i - 1] {
                        return Err(ModelError::invalid(
                            key,
                            format!(
                                "frequencies must increase strictly: {f} Hz follows {} Hz",
                                frequencies[i - 1]
                            ),
                        ));
                    }
                }
                for (i, &s) in psd.iter().enumerate() {
                    non_negative(&format!("psd[{i}]"), s)?;
                }
            }
        }
        Ok(())
    }

    /// The band [f_lo, f_hi] (Hz) the components are spread over.
    pub fn support(&self) -> (f64, f64) {
        match self {
            Spectrum::Band { low, high } => (*low, *high),
            Spectrum::Peak { centre, bandwidth } => {
                let sigma = bandwidth / 2.0;
                (
                    (centre - PEAK_SIGMAS * sigma).max(0.0),
                    centre + PEAK_SIGMAS * sigma,
                )
            }
            Spectrum::Table { frequencies, .. } => {
                (frequencies[0], frequencies[frequencies.len() - 1])
            }
        }
    }

    /// S(f) before rescaling (unit²/Hz for a table; relative for band and peak).
    pub fn shape(&self, f: f64) -> f64 {
        let (lo, hi) = self.support();
        if !(lo..=hi).contains(&f) {
            return 0.0;
        }
        match self {
            Spectrum::Band { .. } => 1.0,
            Spectrum::Peak { centre, bandwidth } => {
                let sigma = bandwidth / 2.0;
                (-0.5 * ((f - centre) / sigma).powi(2)).exp()
            }
            Spectrum::Table { frequencies, psd } => {
                // the segment [f_i, f_{i+1}] that holds f, then linear interpolation
                let i = frequencies
                    .partition_point(|&x| x <= f)
                    .clamp(1, frequencies.len() - 1);
                let (f0, f1) = (frequencies[i - 1], frequencies[i]);
                let u = (f - f0) / (f1 - f0);
                psd[i - 1] + u * (psd[i] - psd[i - 1])
            }
        }
    }
}

/// A disturbance's integral, value and derivative at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DisturbanceSample {
    /// ∫₀ᵗ x dt (rad for `rotation_rate`, m/s for the accelerations).
    pub integral: f64,
    /// x(t) (rad/s or m/s²).
    pub value: f64,
    /// ẋ(t) (rad/s² or m/s³).
    pub derivative: f64,
}

/// One random disturbance, with its realization drawn (see the module docs for the method).
///
/// The parameters are read-only: the realization is drawn from them once, in
/// [`Disturbance::new`], and two disturbances are equal only if their realizations are
/// bit-identical.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    channel: Channel,
    spectrum: Spectrum,
    rms: Option<f64>,
    seed: u64,
    realization: Realization,
}

/// The drawn components, laid out for the evaluation loop.
#[derive(Clone, PartialEq)]
struct Realization {
    /// Δf (Hz).
    df: f64,
    /// f₀, the first component's frequency (Hz).
    f0: f64,
    /// A_k (unit).
    amplitudes: Vec<f64>,
    /// φ_k (rad), in [0, 2π).
    phases: Vec<f64>,
    /// A_k cos φ_k, A_k sin φ_k, 2π f_k, 1/(2π f_k), in blocks of `LANES`, padded with zeros.
    re: Vec<[f64; LANES]>,
    im: Vec<[f64; LANES]>,
    omega: Vec<[f64; LANES]>,
    inv_omega: Vec<[f64; LANES]>,
    /// Σ_k A_k sin φ_k/(2π f_k), so that the integral is zero at t = 0.
    integral_at_zero: f64,
    /// The Chebyshev table on [0, T], when it fits in `MAX_SEGMENTS`.
    table: Option<Table>,
}

impl std::fmt::Debug for Realization {
    // the numbers would run to thousands; their summary says what was drawn
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Realization")
            .field("components", &self.amplitudes.len())
            .field("frequency_step", &self.df)
            .field("first_frequency", &self.f0)
            .field(
                "segments",
                &self.table.as_ref().map(|t| t.coefficients.len()),
            )
            .finish_non_exhaustive()
    }
}

/// Piecewise Chebyshev series of the three sums on [0, end].
#[derive(Debug, Clone, PartialEq)]
struct Table {
    /// The table covers [0, end] (s).
    end: f64,
    /// 1/L, L the segment length (1/s).
    inv_length: f64,
    /// Per segment, the coefficients c₀…c₁₅ of [x, ẋ, ∫x (raw, without `integral_at_zero`)],
    /// so that f(x) = Σ cₙ Tₙ(ξ), ξ ∈ [−1, 1] across the segment.
    coefficients: Vec<[[f64; CHEBYSHEV_POINTS]; 3]>,
    /// The raw integral series at t = 0, so that the tabulated integral is exactly zero there.
    integral_at_zero: f64,
    /// True when the points were computed by FFT (module docs), false by the exact sums.
    by_fft: bool,
}

impl Table {
    /// The table of `r` on [0, end]: the three sums at the Chebyshev points of every segment,
    /// by FFT when the grid allows it (module docs, "Building the table"), else by the exact
    /// sums; then the Chebyshev coefficients of each segment.
    fn build(end: f64, f_hi: f64, r: &Realization) -> Option<Table> {
        const N: usize = CHEBYSHEV_POINTS;
        let half = CHEBYSHEV_REACH / (TAU * f_hi);
        // FFT grid: L = 1/(M Δf) ≤ 2·half with M the smallest 2^a 3^b 5^c that allows it
        let fft = (1.0 / (2.0 * half * r.df))
            .ceil()
            .max(1.0)
            .min(FFT_MAX as f64) as usize;
        let fft = smooth_at_least(fft);
        let fft_length = 1.0 / (fft as f64 * r.df);
        let fft_segments = (end / fft_length).ceil().max(1.0);
        // the FFT pays when M is a few segments at most (K ≥ 2 gives M < 4 S + 4); a grid of
        // one component or a segment the reach forbids takes the exact sums
        let by_fft = fft_length <= 2.0 * half
            && fft_segments <= MAX_SEGMENTS as f64
            && (fft as f64) <= 8.0 * fft_segments + 64.0;
        let (segments, length) = if by_fft {
            (fft_segments as usize, fft_length)
        } else {
            let segments = (end / (2.0 * half)).ceil().max(1.0);
            if segments > MAX_SEGMENTS as f64 {
                return None;
            }
            (segments as usize, end / segments)
        };
        // ξ_i = cos(π(i + ½)/N) and cos(nπ(i + ½)/N), the DCT of the fit
        let angle =
            |n: usize, i: usize| std::f64::consts::PI * n as f64 * (i as f64 + 0.5) / N as f64;
        let xi: [f64; N] = std::array::from_fn(|i| angle(1, i).cos());
        let dct: [[f64; N]; N] =
            std::array::from_fn(|n| std::array::from_fn(|i| angle(n, i).cos()));
        // values[j][i] = [x, ẋ, ∫x raw] at t = j L + τ_i, τ_i = L (1 + ξ_i)/2
        let tau: [f64; N] = std::array::from_fn(|i| 0.5 * length * (1.0 + xi[i]));
        let values = if by_fft {
            fft_values(r, fft, segments, length, &tau)
        } else {
            (0..segments)
                .map(|j| std::array::from_fn(|i| r.sums(j as f64 * length + tau[i])))
                .collect()
        };
        let coefficients = values
            .iter()
            .map(|v: &[[f64; 3]; N]| {
                // cₙ = (2/N) Σ_i f(ξ_i) cos(nπ(i + ½)/N), c₀ halved
                std::array::from_fn(|series| {
                    std::array::from_fn(|n| {
                        let sum: f64 = (0..N).map(|i| v[i][series] * dct[n][i]).sum();
                        sum * if n == 0 { 1.0 } else { 2.0 } / N as f64
                    })
                })
            })
            .collect();
        let mut table = Table {
            end,
            inv_length: 1.0 / length,
            coefficients,
            integral_at_zero: 0.0,
            by_fft,
        };
        table.integral_at_zero = table.eval(0.0)[2];
        Some(table)
    }

    /// [x, ẋ, ∫x raw] at t ∈ [0, end] by Clenshaw's recurrence on the segment that holds t.
    #[inline]
    fn eval(&self, t: f64) -> [f64; 3] {
        let u = t * self.inv_length;
        let j = (u as usize).min(self.coefficients.len() - 1);
        let x = 2.0 * (u - j as f64) - 1.0;
        let c = &self.coefficients[j];
        // b_n = c_n + 2ξ b_{n+1} − b_{n+2}, f = c₀ + ξ b₁ − b₂, the three series side by side
        let (mut b1, mut b2) = ([0.0; 3], [0.0; 3]);
        for n in (1..CHEBYSHEV_POINTS).rev() {
            for s in 0..3 {
                let b = c[s][n] - b2[s] + 2.0 * x * b1[s];
                b2[s] = b1[s];
                b1[s] = b;
            }
        }
        std::array::from_fn(|s| c[s][0] - b2[s] + x * b1[s])
    }
}

/// The parameters of [`Disturbance::new`] that are not the spectrum's own: T > 0, `rms` ≥ 0
/// (required unless the spectrum is a table), a seed that fits a TOML integer.
fn check_parameters(
    spectrum: &Spectrum,
    rms: Option<f64>,
    seed: u64,
    duration: f64,
) -> Result<(), ModelError> {
    positive("duration", duration)?;
    spectrum.validate()?;
    match rms {
        Some(r) => {
            non_negative("rms", r)?;
        }
        None if !matches!(spectrum, Spectrum::Table { .. }) => {
            return Err(ModelError::invalid(
                "rms",
                format!("missing: spectrum \"{}\" needs it", spectrum.name()),
            ));
        }
        None => {}
    }
    if seed > i64::MAX as u64 {
        return Err(ModelError::invalid(
            "seed",
            format!("must be at most {} (a TOML integer), got {seed}", i64::MAX),
        ));
    }
    Ok(())
}

/// A_k = sqrt(2 S(f_k) Δf) at f_k = f0 + k Δf, rescaled so that Σ A_k²/2 = rms² when `rms` is
/// given.
fn amplitudes(
    spectrum: &Spectrum,
    rms: Option<f64>,
    count: usize,
    f0: f64,
    df: f64,
) -> Result<Vec<f64>, ModelError> {
    let mut amplitudes: Vec<f64> = (0..count)
        .map(|k| (2.0 * spectrum.shape(f0 + k as f64 * df) * df).sqrt())
        .collect();
    let mean_square: f64 = amplitudes.iter().map(|a| 0.5 * a * a).sum();
    if let Some(r) = rms {
        if mean_square == 0.0 && r > 0.0 {
            return Err(ModelError::invalid(
                "psd",
                format!(
                    "the table has no power at any of its {count} component frequencies, so it cannot be scaled to rms = {r}"
                ),
            ));
        }
        let scale = if r == 0.0 {
            0.0
        } else {
            r / mean_square.sqrt()
        };
        amplitudes.iter_mut().for_each(|a| *a *= scale);
    }
    Ok(amplitudes)
}

/// φ_k uniform on [0, 2π): the top 53 bits of each ChaCha8 output of `seed`.
fn phases(seed: u64, count: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| TAU * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)))
        .collect()
}

impl Disturbance {
    /// Validate the parameters and draw the realization for a run of `duration` T (s).
    ///
    /// `rms` is required (≥ 0) for `Band` and `Peak`; for a `Table` it is optional and rescales
    /// the table when given. Error keys are relative to the disturbance's own table (`rms`,
    /// `frequencies[2]`); the scenario reader prefixes them with `base.disturbance[i]`.
    pub fn new(
        channel: Channel,
        spectrum: Spectrum,
        rms: Option<f64>,
        seed: u64,
        duration: f64,
    ) -> Result<Disturbance, ModelError> {
        check_parameters(&spectrum, rms, seed, duration)?;

        // the grid: K equal bins tiling [lo, hi], Δf ≤ 1/(2T), at most MAX_COMPONENTS
        let (lo, hi) = spectrum.support();
        let (count, df) = grid(lo, hi, duration)?;
        let f0 = lo + 0.5 * df;
        let amplitudes = amplitudes(&spectrum, rms, count, f0, df)?;
        let phases = phases(seed, count);

        // the evaluation layout
        let blocks = count.div_ceil(LANES);
        let mut re = vec![[0.0; LANES]; blocks];
        let mut im = vec![[0.0; LANES]; blocks];
        let mut omega = vec![[0.0; LANES]; blocks];
        let mut inv_omega = vec![[0.0; LANES]; blocks];
        for k in 0..count {
            let (b, l) = (k / LANES, k % LANES);
            let w = TAU * (f0 + k as f64 * df);
            let (s, c) = phases[k].sin_cos();
            re[b][l] = amplitudes[k] * c;
            im[b][l] = amplitudes[k] * s;
            omega[b][l] = w;
            inv_omega[b][l] = 1.0 / w;
        }
        let mut d = Disturbance {
            channel,
            spectrum,
            rms,
            seed,
            realization: Realization {
                df,
                f0,
                amplitudes,
                phases,
                re,
                im,
                omega,
                inv_omega,
                integral_at_zero: 0.0,
                table: None,
            },
        };
        // the same sum at t = 0, so that the integral is exactly zero there; then the table
        let r = &mut d.realization;
        r.integral_at_zero = r.sums(0.0)[2];
        if count > 0 && !d.is_zero() {
            let r = &d.realization;
            d.realization.table = Table::build(duration, hi, r);
        }
        Ok(d)
    }

    /// The channel it adds to.
    pub fn channel(&self) -> Channel {
        self.channel
    }

    /// The PSD shape.
    pub fn spectrum(&self) -> &Spectrum {
        &self.spectrum
    }

    /// The rms the realization is scaled to (rad/s or m/s²); `None` only for a table, which is
    /// then used at its own level.
    pub fn rms(&self) -> Option<f64> {
        self.rms
    }

    /// Seed of the ChaCha8 generator of the phases.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Δf, the spacing of the component frequencies (Hz).
    pub fn frequency_step(&self) -> f64 {
        self.realization.df
    }

    /// K, the number of components.
    pub fn component_count(&self) -> usize {
        self.realization.amplitudes.len()
    }

    /// The components (f_k Hz, A_k, φ_k rad), by increasing frequency.
    pub fn components(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        let r = &self.realization;
        r.amplitudes
            .iter()
            .zip(&r.phases)
            .enumerate()
            .map(|(k, (&a, &p))| (r.f0 + k as f64 * r.df, a, p))
    }

    /// sqrt(Σ A_k²/2): the realization's rms over any whole number of periods (= `rms` when given).
    pub fn theoretical_rms(&self) -> f64 {
        let r = &self.realization;
        r.amplitudes.iter().map(|a| 0.5 * a * a).sum::<f64>().sqrt()
    }

    /// True when every amplitude is zero (rms = 0, or a table of zeros).
    pub fn is_zero(&self) -> bool {
        self.realization.amplitudes.iter().all(|&a| a == 0.0)
    }

    /// True when [`Disturbance::sample`] reads the Chebyshev table on [0, T] (module docs).
    pub fn is_tabulated(&self) -> bool {
        self.realization.table.is_some()
    }

    /// The integral, value and derivative at time `t` (s): from the Chebyshev table for
    /// t ∈ [0, T], else (and when there is no table) the exact sums. Zero integral at t = 0.
    #[inline]
    pub fn sample(&self, t: f64) -> DisturbanceSample {
        match &self.realization.table {
            Some(tab) if (0.0..=tab.end).contains(&t) => {
                let [value, derivative, integral] = tab.eval(t);
                DisturbanceSample {
                    integral: integral - tab.integral_at_zero,
                    value,
                    derivative,
                }
            }
            _ => self.sample_exact(t),
        }
    }

    /// The integral, value and derivative at time `t` (s) by the exact sums over all components
    /// (the reference the table is built from; cost ∝ K).
    pub fn sample_exact(&self, t: f64) -> DisturbanceSample {
        let [value, derivative, integral] = self.realization.sums(t);
        DisturbanceSample {
            integral: integral - self.realization.integral_at_zero,
            value,
            derivative,
        }
    }

    /// The double integral ∫₀ᵗ∫₀ˢ x dτ ds at time `t` (s) by the exact sums (cost ∝ K; for the
    /// position of a prescribed base under an acceleration disturbance, in output rows only):
    ///
    /// ```text
    /// ∫∫x = Σ_k A_k/ω_k² (cos φ_k − cos(ω_k t + φ_k)) − t·Σ_k A_k sin φ_k/ω_k
    /// ```
    pub fn double_integral(&self, t: f64) -> f64 {
        self.components()
            .map(|(f, a, phi)| {
                let w = TAU * f;
                a / (w * w) * (phi.cos() - (w * t + phi).cos()) - t * a * phi.sin() / w
            })
            .sum()
    }
}

impl Realization {
    /// [Σ A_k cos θ_k, −Σ A_k ω_k sin θ_k, Σ A_k/ω_k sin θ_k] with θ_k = ω_k t + φ_k.
    #[inline]
    fn sums(&self, t: f64) -> [f64; 3] {
        let r = self;
        if r.re.is_empty() {
            return [0.0; 3];
        }
        // z_l = e^{2πi (f₀ + l Δf) t} for the first block, and the step w⁴ = e^{2πi 4Δf t}
        let (s0, c0) = (TAU * r.f0 * t).sin_cos();
        let (s1, c1) = (TAU * r.df * t).sin_cos();
        let mut zr = [0.0; LANES];
        let mut zi = [0.0; LANES];
        (zr[0], zi[0]) = (c0, s0);
        for l in 1..LANES {
            (zr[l], zi[l]) = cmul(zr[l - 1], zi[l - 1], c1, s1);
        }
        let (w2r, w2i) = cmul(c1, s1, c1, s1);
        let (w4r, w4i) = cmul(w2r, w2i, w2r, w2i);

        let mut value = [0.0; LANES];
        let mut derivative = [0.0; LANES];
        let mut integral = [0.0; LANES];
        for b in 0..r.re.len() {
            let (cr, ci, om, inv) = (&r.re[b], &r.im[b], &r.omega[b], &r.inv_omega[b]);
            for l in 0..LANES {
                // A e^{i(ωt + φ)} = (A e^{iφ}) z: its real part is the term of x, its imaginary
                // part gives those of ẋ (× −ω) and of ∫x (× 1/ω)
                let u = cr[l] * zr[l] - ci[l] * zi[l];
                let v = cr[l] * zi[l] + ci[l] * zr[l];
                value[l] += u;
                derivative[l] -= om[l] * v;
                integral[l] += inv[l] * v;
                // z ← z w⁴
                (zr[l], zi[l]) = cmul(zr[l], zi[l], w4r, w4i);
            }
        }
        [
            value.iter().sum(),
            derivative.iter().sum(),
            integral.iter().sum(),
        ]
    }
}

/// K and Δf for the band [lo, hi] over a run of `duration` T: K = ⌈(hi − lo)·2T⌉ bins, capped at
/// `MAX_COMPONENTS` while 1/Δf ≥ T.
fn grid(lo: f64, hi: f64, duration: f64) -> Result<(usize, f64), ModelError> {
    let width = hi - lo;
    let wanted = (width * 2.0 * duration).ceil().max(1.0);
    let count = if wanted > MAX_COMPONENTS as f64 {
        if width / MAX_COMPONENTS as f64 > 1.0 / duration {
            return Err(ModelError::invalid(
                "spectrum",
                format!(
                    "the band [{lo}, {hi}] Hz over a {duration} s run needs more than {MAX_COMPONENTS} components \
                     to keep the realization from repeating (band width × duration must be at most {MAX_COMPONENTS} Hz·s); \
                     narrow the band or shorten the run"
                ),
            ));
        }
        MAX_COMPONENTS
    } else {
        wanted as usize
    };
    Ok((count, width / count as f64))
}

/// Largest FFT of the table's synthesis (2²² points, 64 MB of complex values).
const FFT_MAX: usize = 1 << 22;

/// The smallest 2^a 3^b 5^c ≥ `n` (a size the FFT does fast).
fn smooth_at_least(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1;
    while p5 < best {
        let mut p3 = p5;
        while p3 < best {
            let mut p = p3;
            while p < n {
                p *= 2;
            }
            best = best.min(p);
            p3 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// [x, ẋ, ∫x raw] of `r` at t = j L + τ_i for every segment j < `segments` and node i, with
/// L = 1/(M Δf), M = `fft` (module docs, "Building the table"): one inverse FFT of size M per
/// node and sum.
fn fft_values(
    r: &Realization,
    fft: usize,
    segments: usize,
    length: f64,
    tau: &[f64; CHEBYSHEV_POINTS],
) -> Vec<[[f64; 3]; CHEBYSHEV_POINTS]> {
    use rustfft::num_complex::Complex64;
    let plan = rustfft::FftPlanner::<f64>::new().plan_fft_inverse(fft);
    let mut scratch = vec![Complex64::default(); plan.get_inplace_scratch_len()];
    let mut buf = vec![Complex64::default(); fft];
    let mut out = vec![[[0.0; 3]; CHEBYSHEV_POINTS]; segments];
    // the components C_k = A_k e^{iφ_k} and the weights of the three sums: 1, iω_k, −i/ω_k
    let c: Vec<Complex64> = r
        .amplitudes
        .iter()
        .zip(&r.phases)
        .map(|(&a, &p)| Complex64::from_polar(a, p))
        .collect();
    let omega = |k: usize| TAU * (r.f0 + k as f64 * r.df);
    for (i, &t) in tau.iter().enumerate() {
        // D_k = C_k e^{2πi k Δf τ_i} (the node's offset), so that
        // Σ_k C_k e^{iω_k (jL + τ_i)} = e^{2πi f₀ (jL + τ_i)} · Σ_k D_k e^{2πi kj/M}
        let d: Vec<Complex64> = c
            .iter()
            .enumerate()
            .map(|(k, &ck)| ck * Complex64::cis(TAU * k as f64 * r.df * t))
            .collect();
        for series in 0..3 {
            buf.iter_mut().for_each(|b| *b = Complex64::default());
            for (k, &dk) in d.iter().enumerate() {
                buf[k % fft] += match series {
                    0 => dk,
                    1 => dk * Complex64::new(0.0, omega(k)),
                    _ => dk * Complex64::new(0.0, -1.0 / omega(k)),
                };
            }
            plan.process_with_scratch(&mut buf, &mut scratch);
            for (j, o) in out.iter_mut().enumerate() {
                let phase = Complex64::cis(TAU * r.f0 * (j as f64 * length + t));
                o[i][series] = (phase * buf[j]).re;
            }
        }
    }
    out
}

#[inline(always)]
fn cmul(ar: f64, ai: f64, br: f64, bi: f64) -> (f64, f64) {
    (ar * br - ai * bi, ar * bi + ai * br)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band(low: f64, high: f64, rms: f64, seed: u64, duration: f64) -> Disturbance {
        Disturbance::new(
            Channel::RotationRate,
            Spectrum::Band { low, high },
            Some(rms),
            seed,
            duration,
        )
        .unwrap()
    }

    #[test]
    fn the_recurrence_equals_the_direct_sum() {
        // the lanes and the angle-addition recurrence against one sin_cos per component; the
        // recurrence's rounding grows like k·ε, so 1e-12 of the amplitude sum is ample
        let d = band(0.3, 12.0, 0.7, 5, 20.0);
        assert_eq!(d.component_count(), 468);
        let total: f64 = d.components().map(|(_, a, _)| a).sum();
        for &t in &[0.0, 0.013, 1.7, 9.99, 20.0, 31.0] {
            let s = d.sample_exact(t);
            let (mut x, mut dx, mut ix) = (0.0, 0.0, 0.0);
            for (f, a, p) in d.components() {
                let w = TAU * f;
                let (sn, cs) = (w * t + p).sin_cos();
                x += a * cs;
                dx -= a * w * sn;
                ix += a / w * (sn - p.sin());
            }
            assert!((s.value - x).abs() < 1e-12 * total, "t = {t}");
            assert!(
                (s.derivative - dx).abs() < 1e-12 * total * TAU * 12.0,
                "t = {t}"
            );
            assert!((s.integral - ix).abs() < 1e-12 * total * 20.0, "t = {t}");
        }
        assert_eq!(d.sample_exact(0.0).integral, 0.0);
    }

    #[test]
    fn the_chebyshev_table_matches_the_exact_sums_to_machine_precision() {
        // bound (module docs): 6.4e-16·Σ A_k (·ω_k for ẋ, /ω_k for ∫x) from truncation, plus the
        // rounding of the recurrence in the exact sums, in the table's samples and in the
        // reference alike: up to about K·ε each; allow 1e-15 + 2K·ε of each sum
        for (d, name) in [
            (band(0.0, 10.0, 0.3, 2, 8.0), "band"),
            (
                Disturbance::new(
                    Channel::AccelerationY,
                    Spectrum::Peak {
                        centre: 2.0,
                        bandwidth: 0.5,
                    },
                    Some(1.5),
                    9,
                    8.0,
                )
                .unwrap(),
                "peak",
            ),
        ] {
            assert!(d.is_tabulated(), "{name}");
            assert!(d.realization.table.as_ref().unwrap().by_fft, "{name}");
            let scale = |p: i32| {
                d.components()
                    .map(|(f, a, _)| a * (TAU * f).powi(p))
                    .sum::<f64>()
            };
            let (s0, s1, sm1) = (scale(0), scale(1), scale(-1));
            let mut worst = [0.0f64; 3];
            for i in 0..=80_000 {
                // off the Chebyshev points, segment ends included
                let t = i as f64 * 1e-4;
                let (a, b) = (d.sample(t), d.sample_exact(t));
                worst[0] = worst[0].max((a.value - b.value).abs() / s0);
                worst[1] = worst[1].max((a.derivative - b.derivative).abs() / s1);
                worst[2] = worst[2].max((a.integral - b.integral).abs() / sm1);
            }
            let tol = 1e-15 + 2.0 * d.component_count() as f64 * f64::EPSILON;
            assert!(
                worst.iter().all(|&w| w < tol),
                "{name}: {worst:?} vs {tol:e}"
            );
            assert_eq!(d.sample(0.0).integral, 0.0, "{name}");
        }
    }

    #[test]
    fn a_long_broad_band_table_by_fft_matches_the_exact_sums() {
        // 600 s of 0–10 Hz: K = 8192 (the cap), 13 500 segments, one FFT of 18 432 per node
        let d = band(0.0, 10.0, 0.1, 3, 600.0);
        assert_eq!(d.component_count(), MAX_COMPONENTS);
        let table = d.realization.table.as_ref().expect("tabulated");
        assert!(table.by_fft);
        assert_eq!(smooth_at_least(18_383), 18_432);
        let scale = |p: i32| {
            d.components()
                .map(|(f, a, _)| a * (TAU * f).powi(p))
                .sum::<f64>()
        };
        let (s0, s1, sm1) = (scale(0), scale(1), scale(-1));
        let tol = 1e-15 + 2.0 * d.component_count() as f64 * f64::EPSILON;
        let mut worst = [0.0f64; 3];
        for i in 0..=3000 {
            // irrational steps land anywhere in the segments, both ends included
            let t = (i as f64 * 0.2 * std::f64::consts::FRAC_1_SQRT_2).min(600.0);
            let t = if i == 3000 { 600.0 } else { t };
            let (a, b) = (d.sample(t), d.sample_exact(t));
            worst[0] = worst[0].max((a.value - b.value).abs() / s0);
            worst[1] = worst[1].max((a.derivative - b.derivative).abs() / s1);
            worst[2] = worst[2].max((a.integral - b.integral).abs() / sm1);
        }
        assert!(worst.iter().all(|&w| w < tol), "{worst:?} vs {tol:e}");
    }

    #[test]
    fn one_component_takes_the_exact_sums_at_the_points() {
        // K = 1 (a band narrower than 1/(2T)): M would be far more than the segments
        let d = band(2.0, 2.01, 0.5, 4, 8.0);
        assert_eq!(d.component_count(), 1);
        let table = d.realization.table.as_ref().expect("tabulated");
        assert!(!table.by_fft);
        let amplitude: f64 = d.components().map(|(_, a, _)| a).sum();
        for t in [0.0, 0.37, 4.0, 7.99, 8.0] {
            let (a, b) = (d.sample(t), d.sample_exact(t));
            let e = (a.value - b.value).abs() / amplitude;
            assert!(e < 1e-14, "{t}: {e:e}");
        }
    }

    #[test]
    fn smooth_sizes_are_the_least_products_of_2_3_5() {
        let smooth = |n: usize| {
            let mut m = n;
            for p in [2, 3, 5] {
                while m.is_multiple_of(p) {
                    m /= p;
                }
            }
            m == 1
        };
        for n in 1..2000 {
            let m = smooth_at_least(n);
            assert!(m >= n && smooth(m), "{n} -> {m}");
            assert!((n..m).all(|k| !smooth(k)), "{n} -> {m}");
        }
    }

    #[test]
    fn the_grid_tiles_the_band_with_at_most_half_the_inverse_duration() {
        let d = band(0.0, 10.0, 1.0, 1, 8.0);
        assert_eq!(d.component_count(), 160);
        assert_eq!(d.frequency_step(), 1.0 / 16.0);
        let (f_first, _, _) = d.components().next().unwrap();
        assert_eq!(f_first, 1.0 / 32.0);
        // the cap: 0–10 Hz over 800 s would need 16000 components; 8192 still keep 1/Δf ≥ T
        let (count, df) = grid(0.0, 10.0, 800.0).unwrap();
        assert_eq!(count, MAX_COMPONENTS);
        assert!(1.0 / df >= 800.0);
        // over 1000 s they would not: refused
        let e = Disturbance::new(
            Channel::RotationRate,
            Spectrum::Band {
                low: 0.0,
                high: 10.0,
            },
            Some(1.0),
            1,
            1000.0,
        )
        .unwrap_err();
        assert_eq!(e.key, "spectrum");
    }

    #[test]
    fn table_shape_is_piecewise_linear() {
        let s = Spectrum::Table {
            frequencies: vec![1.0, 2.0, 4.0],
            psd: vec![0.0, 2.0, 1.0],
        };
        assert_eq!(s.shape(0.5), 0.0);
        assert_eq!(s.shape(1.5), 1.0);
        assert_eq!(s.shape(2.0), 2.0);
        assert_eq!(s.shape(3.0), 1.5);
        assert_eq!(s.shape(4.0), 1.0);
        assert_eq!(s.shape(4.5), 0.0);
    }
}
