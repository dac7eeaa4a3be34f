//! DOP853: the explicit Runge–Kutta method of order 8 of Dormand & Prince, with the embedded 5th-
//! and 3rd-order error estimates and the 7th-order dense output "contd8", as in Hairer's code.
//!
//! References: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I,
//! Nonstiff Problems*, 2nd ed., Springer 1993: §II.5 (the method), §II.6 (dense output), §II.4
//! (step-size control and the starting step); and Hairer's public Fortran code `dop853.f`, whose
//! algorithm this module follows step by step. The coefficients are the published ones, digit for
//! digit as printed there (SciPy's `dop853_coefficients.py` has the same numbers); unit tests
//! check them against the order conditions.
//!
//! ## One step, from (t, y) with step h
//!
//! ```text
//! k_1  = f(t, y)                                    (the k_13 of the previous step: FSAL)
//! k_i  = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)        i = 2..12
//! y_1  = y + h Σ_j b_j k_j                            order 8
//! k_13 = f(t + h, y_1)                                after acceptance only
//! ```
//!
//! ## Error norm (Hairer's, over the n components under error control)
//!
//! ```text
//! sk_i = atol_i + rtol_i · max(|y_i|, |y_1,i|)
//! E5   = Σ_i (Σ_j e5_j k_j,i / sk_i)²               e5: 5th-order embedded error weights
//! E3   = Σ_i (Σ_j e3_j k_j,i / sk_i)²               e3 = b − b̂: 3rd-order embedded error weights
//! err  = |h| · E5 / sqrt(n · (E5 + 0.01 E3))          (err = 0 when E5 = E3 = 0)
//! ```
//!
//! Components with rtol 0 and atol ≥ [`UNCONTROLLED`] ride along: their terms in E5, E3 vanish
//! (divided by 1e30) and they are not counted in n, so they change no step (Hairer's n counts
//! every component; here that would make the energy works, integrated only when their columns
//! are asked for, change the motion).
//!
//! ## Step-size control (Hairer's defaults for DOP853)
//!
//! ```text
//! accept when err ≤ 1
//! fac   = clamp(err^(1/8 − 0.2 β) / facold^β / safe,  1/fac2,  1/fac1)
//! h_new = h / fac                   (after a rejection: h_new = h · max(fac1, safe / err^(1/8)))
//! ```
//!
//! with safe = 0.9, fac1 = 0.333, fac2 = 6, β = 0 (no Lund stabilization; Hairer's DOP853 default,
//! DOPRI5's is 0.04), facold = max(err, 1e-4) of the last accepted step. After an accepted step
//! h_new is capped at h_max, and right after a rejection it may not grow. A step that would end
//! within 1 % of the end of the interval is stretched to end exactly there.
//!
//! ## Dense output (contd8), for t = t_old + s h in the last accepted step
//!
//! ```text
//! u(s) = r_0 + s (r_1 + s'(r_2 + s (r_3 + s'(r_4 + s (r_5 + s'(r_6 + s r_7))))))      s' = 1 − s
//! r_0 = y,  r_1 = y_1 − y,  r_2 = h k_1 − r_1,  r_3 = r_1 − h k_13 − r_2,
//! r_m = h Σ_j d_mj k_j     m = 4..7, j over k_1, k_6..k_13 and the three extra stages
//! k_14..k_16 (at t + 0.1 h, 0.2 h, 7/9 h)
//! ```
//!
//! s and s' alternate at every level of the nesting (u(0) = y, u(1) = y_1, u'(0) = h k_1,
//! u'(1) = h k_13). The three extra stages are evaluated only for a step that an output time falls
//! strictly inside (Hairer evaluates them after every accepted step when dense output is on).
//!
//! ## Failures
//!
//! More than `max_steps` steps (accepted plus rejected) → [`SimError::TooManySteps`];
//! 0.1 h ≤ |t| · 2.3e-16 (Hairer's `uround`) → [`SimError::StepTooSmall`]; a non-finite error
//! estimate (a stage or y_1 not finite) → [`SimError::NonFinite`] at the step's start.

// The coefficients are kept exactly as published, with more digits than an f64 holds.
#![allow(clippy::excessive_precision)]

use std::ops::ControlFlow;

use crate::error::SimError;
use crate::state::StateVec;

/// Hairer's rounding unit (`uround` of `dop853.f`), for the step-size underflow test.
const UROUND: f64 = 2.3e-16;
/// Safety factor of the step-size prediction.
pub const SAFE: f64 = 0.9;
/// Smallest step ratio h_new / h.
pub const FAC1: f64 = 0.333;
/// Largest step ratio h_new / h.
pub const FAC2: f64 = 6.0;
/// Lund stabilization exponent β (0: the plain controller, Hairer's DOP853 default).
pub const BETA: f64 = 0.0;

/// Nodes c_1..c_16 (c_13 = 1 is the FSAL stage, c_14..c_16 the dense-output stages).
const C: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

// Rows of the Butcher matrix, as (j, a_ij) with j counted from 0 (k_1 is j = 0); only the
// nonzero entries.
const A2: [(usize, f64); 1] = [(0, 5.26001519587677318785587544488e-2)];
const A3: [(usize, f64); 2] = [
    (0, 1.97250569845378994544595329183e-2),
    (1, 5.91751709536136983633785987549e-2),
];
const A4: [(usize, f64); 2] = [
    (0, 2.95875854768068491816892993775e-2),
    (2, 8.87627564304205475450678981324e-2),
];
const A5: [(usize, f64); 3] = [
    (0, 2.41365134159266685502369798665e-1),
    (2, -8.84549479328286085344864962717e-1),
    (3, 9.24834003261792003115737966543e-1),
];
const A6: [(usize, f64); 3] = [
    (0, 3.7037037037037037037037037037e-2),
    (3, 1.70828608729473871279604482173e-1),
    (4, 1.25467687566822425016691814123e-1),
];
const A7: [(usize, f64); 4] = [
    (0, 3.7109375e-2),
    (3, 1.70252211019544039314978060272e-1),
    (4, 6.02165389804559606850219397283e-2),
    (5, -1.7578125e-2),
];
const A8: [(usize, f64); 5] = [
    (0, 3.70920001185047927108779319836e-2),
    (3, 1.70383925712239993810214054705e-1),
    (4, 1.07262030446373284651809199168e-1),
    (5, -1.53194377486244017527936158236e-2),
    (6, 8.27378916381402288758473766002e-3),
];
const A9: [(usize, f64); 6] = [
    (0, 6.24110958716075717114429577812e-1),
    (3, -3.36089262944694129406857109825),
    (4, -8.68219346841726006818189891453e-1),
    (5, 2.75920996994467083049415600797e1),
    (6, 2.01540675504778934086186788979e1),
    (7, -4.34898841810699588477366255144e1),
];
const A10: [(usize, f64); 7] = [
    (0, 4.77662536438264365890433908527e-1),
    (3, -2.48811461997166764192642586468),
    (4, -5.90290826836842996371446475743e-1),
    (5, 2.12300514481811942347288949897e1),
    (6, 1.52792336328824235832596922938e1),
    (7, -3.32882109689848629194453265587e1),
    (8, -2.03312017085086261358222928593e-2),
];
const A11: [(usize, f64); 8] = [
    (0, -9.3714243008598732571704021658e-1),
    (3, 5.18637242884406370830023853209),
    (4, 1.09143734899672957818500254654),
    (5, -8.14978701074692612513997267357),
    (6, -1.85200656599969598641566180701e1),
    (7, 2.27394870993505042818970056734e1),
    (8, 2.49360555267965238987089396762),
    (9, -3.0467644718982195003823669022),
];
const A12: [(usize, f64); 9] = [
    (0, 2.27331014751653820792359768449),
    (3, -1.05344954667372501984066689879e1),
    (4, -2.00087205822486249909675718444),
    (5, -1.79589318631187989172765950534e1),
    (6, 2.79488845294199600508499808837e1),
    (7, -2.85899827713502369474065508674),
    (8, -8.87285693353062954433549289258),
    (9, 1.23605671757943030647266201528e1),
    (10, 6.43392746015763530355970484046e-1),
];
/// The weights b_j of the 8th-order solution (the row a_13,j of the FSAL stage).
const B: [(usize, f64); 8] = [
    (0, 5.42937341165687622380535766363e-2),
    (5, 4.45031289275240888144113950566),
    (6, 1.89151789931450038304281599044),
    (7, -5.8012039600105847814672114227),
    (8, 3.1116436695781989440891606237e-1),
    (9, -1.52160949662516078556178806805e-1),
    (10, 2.01365400804030348374776537501e-1),
    (11, 4.47106157277725905176885569043e-2),
];
const A14: [(usize, f64); 8] = [
    (0, 5.61675022830479523392909219681e-2),
    (6, 2.53500210216624811088794765333e-1),
    (7, -2.46239037470802489917441475441e-1),
    (8, -1.24191423263816360469010140626e-1),
    (9, 1.5329179827876569731206322685e-1),
    (10, 8.20105229563468988491666602057e-3),
    (11, 7.56789766054569976138603589584e-3),
    (12, -8.298e-3),
];
const A15: [(usize, f64); 8] = [
    (0, 3.18346481635021405060768473261e-2),
    (5, 2.83009096723667755288322961402e-2),
    (6, 5.35419883074385676223797384372e-2),
    (7, -5.49237485713909884646569340306e-2),
    (10, -1.08347328697249322858509316994e-4),
    (11, 3.82571090835658412954920192323e-4),
    (12, -3.40465008687404560802977114492e-4),
    (13, 1.41312443674632500278074618366e-1),
];
const A16: [(usize, f64); 8] = [
    (0, -4.28896301583791923408573538692e-1),
    (5, -4.69762141536116384314449447206),
    (6, 7.68342119606259904184240953878),
    (7, 4.06898981839711007970213554331),
    (8, 3.56727187455281109270669543021e-1),
    (12, -1.39902416515901462129418009734e-3),
    (13, 2.9475147891527723389556272149),
    (14, -9.15095847217987001081870187138),
];

/// Weights of the 5th-order error estimate (Hairer's `er1`, `er6`..`er12`), on the stages of `B`.
const E5: [f64; 8] = [
    0.1312004499419488073250102996e-01,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952e+00,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290e+00,
    0.3341791187130174790297318841e+00,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
];
/// The 3rd-order weights b̂ (Hairer's `bhh1..3`, on k_1, k_9 and k_12).
const BHH: [f64; 3] = [
    0.244094488188976377952755905512e+00,
    0.733846688281611857341361741547e+00,
    0.220588235294117647058823529412e-01,
];
/// Weights of the 3rd-order error estimate e3 = b − b̂, on the stages of `B`.
const E3: [f64; 8] = [
    B[0].1 - BHH[0],
    B[1].1,
    B[2].1,
    B[3].1,
    B[4].1 - BHH[1],
    B[5].1,
    B[6].1,
    B[7].1 - BHH[2],
];

/// The stages the dense-output coefficients r_4..r_7 use: k_1, k_6..k_16.
const D_STAGES: [usize; 12] = [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];
/// d_mj of r_m = h Σ_j d_mj k_j, m = 4..7 (rows), on the stages of `D_STAGES` (columns).
const D: [[f64; 12]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.56671495351937776962531783590e+00,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490e+00,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290e+00,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740e+00,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];

/// Tolerances and limits of one [`Dop853::solve`].
#[derive(Debug, Clone, Copy)]
pub struct Settings<'a> {
    /// rtol_i, one per component (≥ 0).
    pub rtol: &'a [f64],
    /// atol_i, one per component (> 0 where rtol_i = 0); [`UNCONTROLLED`] with rtol_i = 0 takes a
    /// component out of the error control: it neither steers the step nor counts in the n of
    /// the error norm, so adding such components (the energy works) leaves the steps unchanged.
    pub atol: &'a [f64],
    /// The largest step h_max (in units of t), > 0.
    pub h_max: f64,
    /// The first step; 0 lets Hairer's `hinit` choose it. With `h_initial = h_max` and
    /// tolerances loose enough that no step is rejected, the steps are all equal (order tests).
    pub h_initial: f64,
    /// The largest number of steps, accepted plus rejected.
    pub max_steps: usize,
}

/// The atol (with rtol 0) of a component that rides along out of error control.
pub const UNCONTROLLED: f64 = 1e30;

impl Settings<'_> {
    /// The number of components under error control: all but those with rtol 0 and atol
    /// [`UNCONTROLLED`] or more (at least 1).
    pub fn controlled(&self) -> usize {
        self.rtol
            .iter()
            .zip(self.atol)
            .filter(|&(&r, &a)| !(r == 0.0 && a >= UNCONTROLLED))
            .count()
            .max(1)
    }
}

/// Counters of one [`Dop853::solve`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (all of them; Hairer's `nrejct` leaves out those before the first
    /// accepted step).
    pub rejected: usize,
    /// Evaluations of f: 1 at the start, 1 for `hinit`, 11 per step tried, 1 more per accepted
    /// step (k_13) and 3 per step whose dense output was used.
    pub evaluations: usize,
}

/// The buffers of the integrator, allocated once and reused by every [`Dop853::solve`].
#[derive(Debug, Clone)]
pub struct Dop853<S> {
    /// k_1..k_16: stage derivatives (k_13 = f(t + h, y_1); k_14..k_16 for the dense output).
    k: [S; 16],
    /// y at the start of the current step.
    y: S,
    /// y_1, the 8th-order solution at the end of the step.
    y1: S,
    /// The argument of the stage being evaluated.
    ys: S,
    /// r_0..r_7 of the dense output of the last accepted step (written by `prepare_dense`).
    cont: [S; 8],
}

/// Before step `steps` (counted from 0) from `t` with `h`: the step budget and a step still
/// above round-off (`dop853.f`'s "step size too small" test).
#[inline]
fn check_step(t: f64, h: f64, steps: usize, settings: &Settings<'_>) -> Result<(), SimError> {
    if steps >= settings.max_steps {
        return Err(SimError::TooManySteps {
            time: t,
            max_steps: settings.max_steps,
            advice: "raise solver.max_steps or loosen the tolerances",
        });
    }
    if h.is_nan() || 0.1 * h <= t.abs() * UROUND {
        return Err(SimError::StepTooSmall { time: t });
    }
    Ok(())
}

/// Hairer's step-size control (with β = [`BETA`] the Lund stabilization of `dop853.f`).
#[derive(Debug, Clone, Copy)]
struct StepControl {
    /// err^(1/8 − 0.2 β)'s exponent.
    expo1: f64,
    /// max(err, 1e-4) of the last accepted step.
    facold: f64,
    /// Whether the last step tried was rejected.
    reject: bool,
}

impl StepControl {
    fn new() -> Self {
        StepControl {
            expo1: 1.0 / 8.0 - BETA * 0.2,
            facold: 1e-4,
            reject: false,
        }
    }

    /// After a step of size `h` with error norm `err`: `Ok(next h)` if it is accepted
    /// (err ≤ 1), `Err(smaller h)` if it is rejected.
    #[inline]
    fn next(&mut self, h: f64, err: f64, h_max: f64) -> Result<f64, f64> {
        // h_new = h / clamp(err^expo1 / facold^β / safe, 1/fac2, 1/fac1)
        let fac11 = err.powf(self.expo1);
        let fac = (fac11 / self.facold.powf(BETA) / SAFE).clamp(1.0 / FAC2, 1.0 / FAC1);
        if err <= 1.0 {
            self.facold = err.max(1e-4);
            let mut h_new = (h / fac).min(h_max);
            // no growth right after a rejection
            if self.reject {
                h_new = h_new.min(h);
            }
            self.reject = false;
            Ok(h_new)
        } else {
            // rejected: h_new = h / min(1/fac1, err^expo1 / safe)
            self.reject = true;
            Err(h / (1.0 / FAC1).min(fac11 / SAFE))
        }
    }
}

/// out = y + h Σ_j a_j k_j over one sparse row of A.
#[inline(always)]
fn combine<S: StateVec, const L: usize>(
    out: &mut [f64],
    y: &[f64],
    h: f64,
    row: &[(usize, f64); L],
    k: &[S; 16],
) {
    for c in 0..out.len() {
        let mut s = 0.0;
        for &(j, a) in row {
            s += a * k[j].as_ref()[c];
        }
        out[c] = y[c] + h * s;
    }
}

/// k_i = f(t + c_i h, y + h Σ_j a_ij k_j) for stage i (counted from 0).
#[inline(always)]
fn stage<S: StateVec, F: FnMut(f64, &S, &mut S), const L: usize>(
    w: &mut Dop853<S>,
    f: &mut F,
    t: f64,
    h: f64,
    i: usize,
    row: &[(usize, f64); L],
) {
    combine(w.ys.as_mut(), w.y.as_ref(), h, row, &w.k);
    f(t + C[i] * h, &w.ys, &mut w.k[i]);
}

impl<S: StateVec> Dop853<S> {
    /// Buffers for states shaped like `template` (its values are not used).
    pub fn new(template: &S) -> Self {
        Dop853 {
            k: std::array::from_fn(|_| template.clone()),
            y: template.clone(),
            y1: template.clone(),
            ys: template.clone(),
            cont: std::array::from_fn(|_| template.clone()),
        }
    }

    /// Integrate y' = f(t, y) from (t0, y0) to t_end > t0, calling `solout` after every
    /// accepted step (the last one ends exactly at t_end); `ControlFlow::Break` from it stops the
    /// integration early (still `Ok`: the caller knows why it stopped).
    ///
    /// `f(t, y, dydt)` writes dy/dt into `dydt`.
    pub fn solve<F, O>(
        &mut self,
        f: &mut F,
        t0: f64,
        t_end: f64,
        y0: &S,
        settings: &Settings<'_>,
        solout: &mut O,
    ) -> Result<Stats, SimError>
    where
        F: FnMut(f64, &S, &mut S),
        O: FnMut(&mut Step<'_, S, F>) -> ControlFlow<()>,
    {
        self.check_arguments(t0, t_end, y0, settings);
        let mut stats = Stats::default();
        let mut t = t0;
        self.y.as_mut().copy_from_slice(y0.as_ref());

        // k_1 = f(t0, y0) and the first step
        f(t, &self.y, &mut self.k[0]);
        stats.evaluations += 1;
        let mut h = if settings.h_initial > 0.0 {
            settings.h_initial.min(settings.h_max)
        } else {
            stats.evaluations += 1;
            self.hinit(f, t, settings)
        };

        let controlled = settings.controlled();
        let mut control = StepControl::new();
        let mut last = false;
        let mut steps = 0;
        loop {
            check_step(t, h, steps, settings)?;
            // a step ending within 1 % of t_end ends there
            if t + 1.01 * h - t_end > 0.0 {
                h = t_end - t;
                last = true;
            }
            steps += 1;

            // the twelve stages: k_2..k_12
            self.stages(f, t, h);
            stats.evaluations += 11;
            // y_1 and err
            let err = self.solution_and_error(h, settings.rtol, settings.atol, controlled);
            if !err.is_finite() {
                return Err(SimError::NonFinite {
                    time: t,
                    field: "state",
                });
            }

            // the step size control accepts (err ≤ 1) or rejects the step, and gives the next h
            match control.next(h, err, settings.h_max) {
                Ok(h_new) => {
                    let t1 = if last { t_end } else { t + h };
                    let flow = self.accept(f, solout, t, t1, h, &mut stats);
                    t = t1;
                    if last || flow.is_break() {
                        return Ok(stats);
                    }
                    h = h_new;
                }
                Err(h_new) => {
                    last = false;
                    stats.rejected += 1;
                    h = h_new;
                }
            }
        }
    }

    /// An accepted step from `t0` to `t1`: k_13 = f(t1, y_1), `solout`, then y ← y_1 and
    /// k_1 ← k_13.
    #[inline(always)]
    fn accept<F, O>(
        &mut self,
        f: &mut F,
        solout: &mut O,
        t0: f64,
        t1: f64,
        h: f64,
        stats: &mut Stats,
    ) -> ControlFlow<()>
    where
        F: FnMut(f64, &S, &mut S),
        O: FnMut(&mut Step<'_, S, F>) -> ControlFlow<()>,
    {
        stats.accepted += 1;
        f(t1, &self.y1, &mut self.k[12]);
        stats.evaluations += 1;
        let mut step = Step {
            w: self,
            f,
            t0,
            t1,
            h,
            dense_ready: false,
        };
        let flow = solout(&mut step);
        if step.dense_ready {
            stats.evaluations += 3;
        }
        std::mem::swap(&mut self.y, &mut self.y1);
        self.k.swap(0, 12);
        flow
    }

    /// The shapes and the interval [`Dop853::solve`] needs (a caller's bug otherwise: panics).
    fn check_arguments(&self, t0: f64, t_end: f64, y0: &S, settings: &Settings<'_>) {
        let n = y0.as_ref().len();
        assert_eq!(self.y.as_ref().len(), n, "state length");
        assert_eq!(settings.rtol.len(), n, "rtol length");
        assert_eq!(settings.atol.len(), n, "atol length");
        assert!(t_end > t0, "t_end must be after t0");
        assert!(settings.h_max > 0.0, "h_max must be positive");
    }

    /// Hairer's `hinit`: a first step from an explicit Euler step, such that
    /// h⁸ · max(‖f(t0, y0)‖, ‖y''‖) ≈ 0.01 (norms weighted by sk_i = atol_i + rtol_i |y_i|,
    /// unnormalized sums as in `dop853.f`). Uses k_1 = f(t0, y0); one more evaluation.
    fn hinit<F: FnMut(f64, &S, &mut S)>(&mut self, f: &mut F, t: f64, s: &Settings<'_>) -> f64 {
        let sk = |i: usize, y: f64| s.atol[i] + s.rtol[i] * y.abs();
        // h = 0.01 ‖y0‖ / ‖f0‖
        let (mut dnf, mut dny) = (0.0, 0.0);
        for (i, (&y, &f0)) in self.y.as_ref().iter().zip(self.k[0].as_ref()).enumerate() {
            dnf += (f0 / sk(i, y)).powi(2);
            dny += (y / sk(i, y)).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(s.h_max);
        // an explicit Euler step, and y'' ≈ (f(t + h, y + h f0) − f0) / h
        for ((ys, &y), &f0) in self
            .ys
            .as_mut()
            .iter_mut()
            .zip(self.y.as_ref())
            .zip(self.k[0].as_ref())
        {
            *ys = y + h * f0;
        }
        f(t + h, &self.ys, &mut self.k[1]);
        let mut der2 = 0.0;
        for (i, &y) in self.y.as_ref().iter().enumerate() {
            der2 += ((self.k[1].as_ref()[i] - self.k[0].as_ref()[i]) / sk(i, y)).powi(2);
        }
        let der2 = der2.sqrt() / h;
        // h1 = (0.01 / max(‖y''‖, ‖f0‖))^(1/8)
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        (100.0 * h).min(h1).min(s.h_max)
    }

    /// k_2..k_12 of a step from (t, y) with step h.
    fn stages<F: FnMut(f64, &S, &mut S)>(&mut self, f: &mut F, t: f64, h: f64) {
        stage(self, f, t, h, 1, &A2);
        stage(self, f, t, h, 2, &A3);
        stage(self, f, t, h, 3, &A4);
        stage(self, f, t, h, 4, &A5);
        stage(self, f, t, h, 5, &A6);
        stage(self, f, t, h, 6, &A7);
        stage(self, f, t, h, 7, &A8);
        stage(self, f, t, h, 8, &A9);
        stage(self, f, t, h, 9, &A10);
        stage(self, f, t, h, 10, &A11);
        stage(self, f, t, h, 11, &A12);
    }

    /// y_1 = y + h Σ b_j k_j into `self.y1`, and the error norm err of the module docs over the
    /// `controlled` components under error control ([`Settings::controlled`]).
    fn solution_and_error(&mut self, h: f64, rtol: &[f64], atol: &[f64], controlled: usize) -> f64 {
        let n = self.y.as_ref().len();
        let (y, y1) = (self.y.as_ref(), self.y1.as_mut());
        let (mut e5, mut e3) = (0.0, 0.0);
        for c in 0..n {
            let (mut sb, mut s5, mut s3) = (0.0, 0.0, 0.0);
            for (m, &(j, b)) in B.iter().enumerate() {
                let kj = self.k[j].as_ref()[c];
                sb += b * kj;
                s5 += E5[m] * kj;
                s3 += E3[m] * kj;
            }
            y1[c] = y[c] + h * sb;
            // sk = atol + rtol · max(|y|, |y_1|)
            let sk = atol[c] + rtol[c] * y[c].abs().max(y1[c].abs());
            e5 += (s5 / sk).powi(2);
            e3 += (s3 / sk).powi(2);
        }
        // err = |h| E5 / sqrt(n (E5 + 0.01 E3)), n the components under error control
        let mut deno = e5 + 0.01 * e3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * e5 * (1.0 / (controlled as f64 * deno)).sqrt()
    }

    /// r_0..r_7 of the step just accepted (y, y_1, k_1..k_13 in place): k_14..k_16, 3 evaluations.
    fn prepare_dense<F: FnMut(f64, &S, &mut S)>(&mut self, f: &mut F, t: f64, h: f64) {
        stage(self, f, t, h, 13, &A14);
        stage(self, f, t, h, 14, &A15);
        stage(self, f, t, h, 15, &A16);
        let n = self.y.as_ref().len();
        for c in 0..n {
            let (y, y1) = (self.y.as_ref()[c], self.y1.as_ref()[c]);
            let (k1, k13) = (self.k[0].as_ref()[c], self.k[12].as_ref()[c]);
            // r_0 = y, r_1 = y_1 − y, r_2 = h k_1 − r_1, r_3 = r_1 − h k_13 − r_2
            let dy = y1 - y;
            let bspl = h * k1 - dy;
            self.cont[0].as_mut()[c] = y;
            self.cont[1].as_mut()[c] = dy;
            self.cont[2].as_mut()[c] = bspl;
            self.cont[3].as_mut()[c] = dy - h * k13 - bspl;
            // r_m = h Σ_j d_mj k_j
            for (m, d) in D.iter().enumerate() {
                let mut s = 0.0;
                for (&dj, &j) in d.iter().zip(&D_STAGES) {
                    s += dj * self.k[j].as_ref()[c];
                }
                self.cont[4 + m].as_mut()[c] = h * s;
            }
        }
    }

    /// u(s) of the module docs into `out`.
    fn contd8(&self, s: f64, out: &mut [f64]) {
        let s1 = 1.0 - s;
        let r = |m: usize, c: usize| self.cont[m].as_ref()[c];
        for (c, o) in out.iter_mut().enumerate() {
            // innermost first: r_6 + s r_7, then s' and s alternate outwards
            let mut u = r(6, c) + s * r(7, c);
            u = r(5, c) + s1 * u;
            u = r(4, c) + s * u;
            u = r(3, c) + s1 * u;
            u = r(2, c) + s * u;
            u = r(1, c) + s1 * u;
            *o = r(0, c) + s * u;
        }
    }
}

/// The step just accepted, handed to the `solout` callback of [`Dop853::solve`]: its ends and
/// its dense output.
pub struct Step<'a, S, F> {
    w: &'a mut Dop853<S>,
    f: &'a mut F,
    t0: f64,
    t1: f64,
    h: f64,
    dense_ready: bool,
}

impl<S: StateVec, F: FnMut(f64, &S, &mut S)> Step<'_, S, F> {
    /// Where the step starts.
    pub fn t_prev(&self) -> f64 {
        self.t0
    }

    /// Where the step ends.
    pub fn t(&self) -> f64 {
        self.t1
    }

    /// The state at [`Step::t_prev`].
    pub fn y_prev(&self) -> &[f64] {
        self.w.y.as_ref()
    }

    /// The state at [`Step::t`] (the 8th-order solution y_1).
    pub fn y(&self) -> &[f64] {
        self.w.y1.as_ref()
    }

    /// The 7th-order dense output at `t` (within the step) into `out`. The first call of a step
    /// evaluates the three extra stages.
    pub fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        if !self.dense_ready {
            self.w.prepare_dense(self.f, self.t0, self.h);
            self.dense_ready = true;
        }
        self.w.contd8((t - self.t0) / self.h, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row of A, as (stage index from 0, row).
    fn rows() -> Vec<(usize, Vec<(usize, f64)>)> {
        vec![
            (1, A2.to_vec()),
            (2, A3.to_vec()),
            (3, A4.to_vec()),
            (4, A5.to_vec()),
            (5, A6.to_vec()),
            (6, A7.to_vec()),
            (7, A8.to_vec()),
            (8, A9.to_vec()),
            (9, A10.to_vec()),
            (10, A11.to_vec()),
            (11, A12.to_vec()),
            (12, B.to_vec()),
            (13, A14.to_vec()),
            (14, A15.to_vec()),
            (15, A16.to_vec()),
        ]
    }

    #[test]
    fn rows_of_a_sum_to_the_nodes() {
        // Σ_j a_ij = c_i; the coefficients carry 30 digits, so only f64 round-off remains,
        // except on the dense-output rows, printed by Hairer with fewer digits (a_14,13 = −8.298e-3)
        for (i, row) in rows() {
            assert!(row.iter().all(|&(j, _)| j < i), "row {i} is explicit");
            let sum: f64 = row.iter().map(|r| r.1).sum();
            let tol = if i >= 13 { 1e-12 } else { 1e-14 };
            assert!((sum - C[i]).abs() < tol, "row {i}: {sum} vs {}", C[i]);
        }
    }

    #[test]
    fn weights_meet_the_quadrature_conditions_to_order_8() {
        // Σ b_j c_j^(q−1) = 1/q for q = 1..8; and both error estimates vanish on constants
        for q in 1..=8 {
            let s: f64 = B.iter().map(|&(j, b)| b * C[j].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "q {q}: {s}");
        }
        assert!(E5.iter().sum::<f64>().abs() < 1e-14);
        assert!(E3.iter().sum::<f64>().abs() < 1e-14);
        // b̂ is a 3rd-order quadrature: Σ b̂ c^(q−1) = 1/q for q = 1..3
        for q in 1..=3 {
            let s =
                BHH[0] * C[0].powi(q - 1) + BHH[1] * C[8].powi(q - 1) + BHH[2] * C[11].powi(q - 1);
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "b̂, q {q}: {s}");
        }
    }

    #[test]
    fn weights_meet_tree_conditions_of_orders_3_to_5() {
        // a few of the 200 order conditions beyond quadrature:
        // Σ b_i a_ij c_j = 1/6, Σ b_i c_i a_ij c_j = 1/8, Σ b_i a_ij c_j² = 1/12,
        // Σ b_i a_ij a_jk c_k = 1/24, Σ b_i a_ij c_j³ = 1/20
        let mut a = [[0.0; 16]; 16];
        for (i, row) in rows() {
            for (j, v) in row {
                a[i][j] = v;
            }
        }
        let ac = |p: i32| -> Vec<f64> {
            (0..16)
                .map(|i| (0..16).map(|j| a[i][j] * C[j].powi(p)).sum())
                .collect()
        };
        let (ac1, ac2, ac3) = (ac(1), ac(2), ac(3));
        let aac: Vec<f64> = (0..16)
            .map(|i| (0..16).map(|j| a[i][j] * ac1[j]).sum())
            .collect();
        let bsum = |g: &dyn Fn(usize) -> f64| B.iter().map(|&(i, b)| b * g(i)).sum::<f64>();
        for (label, got, want) in [
            ("b·A·c", bsum(&|i| ac1[i]), 1.0 / 6.0),
            ("b·C·A·c", bsum(&|i| C[i] * ac1[i]), 1.0 / 8.0),
            ("b·A·c²", bsum(&|i| ac2[i]), 1.0 / 12.0),
            ("b·A·A·c", bsum(&|i| aac[i]), 1.0 / 24.0),
            ("b·A·c³", bsum(&|i| ac3[i]), 1.0 / 20.0),
        ] {
            assert!((got - want).abs() < 1e-13, "{label}: {got} vs {want}");
        }
    }

    fn loose(n: usize) -> (Vec<f64>, Vec<f64>) {
        (vec![1e30; n], vec![1e30; n])
    }

    #[test]
    fn one_step_integrates_polynomials_exactly() {
        // y' = 8t⁷ (quadrature): the step end point is exact (order 8); y' = 7t⁶: the dense
        // output is exact at every s (order 7 of contd8). Regression for a swapped s/(1 − s) in
        // the nesting of r_4..r_7, which made the crate's dense output inaccurate between steps.
        for (p, exact_inside) in [(7, false), (6, true)] {
            let mut f = |t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| {
                dy[0] = (p + 1) as f64 * t.powi(p);
            };
            let (rtol, atol) = loose(1);
            let settings = Settings {
                rtol: &rtol,
                atol: &atol,
                h_max: 1.0,
                h_initial: 1.0,
                max_steps: 10,
            };
            let mut w = Dop853::new(&[0.0]);
            let mut worst = 0.0f64;
            let mut end = f64::NAN;
            let stats = w
                .solve(&mut f, 0.0, 1.0, &[0.0], &settings, &mut |step| {
                    end = step.y()[0];
                    for k in 1..20 {
                        let s = k as f64 / 20.0;
                        let mut u = [0.0];
                        step.interpolate(s, &mut u);
                        worst = worst.max((u[0] - s.powi(p + 1)).abs());
                    }
                    ControlFlow::Continue(())
                })
                .unwrap();
            assert_eq!((stats.accepted, stats.rejected), (1, 0));
            assert_eq!(stats.evaluations, 1 + 11 + 1 + 3);
            assert!((end - 1.0).abs() < 1e-14, "p {p}: y(1) = {end}");
            if exact_inside {
                assert!(worst < 1e-14, "p {p}: dense output off by {worst:e}");
            } else {
                // degree 8 is beyond contd8: a real, small interpolation error
                assert!(worst > 1e-8 && worst < 1e-2, "p {p}: {worst:e}");
            }
        }
    }

    #[test]
    fn dense_output_matches_the_step_ends_and_derivatives() {
        // u(0) = y, u(1) = y_1 exactly; u'(0) = h k_1 and u'(1) = h k_13 (by differences)
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            *dy = [y[1], -y[0].sin()];
        };
        let (rtol, atol) = ([1e-10; 2], [1e-12; 2]);
        let settings = Settings {
            rtol: &rtol,
            atol: &atol,
            h_max: 0.3,
            h_initial: 0.3,
            max_steps: 10,
        };
        let mut w = Dop853::new(&[0.0; 2]);
        let mut checked = false;
        w.solve(&mut f, 0.0, 0.3, &[1.0, 0.0], &settings, &mut |step| {
            let (t0, t1) = (step.t_prev(), step.t());
            let (y0, y1) = (step.y_prev().to_vec(), step.y().to_vec());
            let mut u = [0.0; 2];
            step.interpolate(t0, &mut u);
            assert_eq!(u.to_vec(), y0);
            step.interpolate(t1, &mut u);
            assert!((u[0] - y1[0]).abs() < 1e-15 && (u[1] - y1[1]).abs() < 1e-15);
            // central difference at the ends (one-sided, step 1e-5): derivative within 1e-8
            let d = 1e-5;
            let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
            step.interpolate(t0 + d, &mut a);
            step.interpolate(t0 + 2.0 * d, &mut b);
            let slope0 = (-3.0 * y0[0] + 4.0 * a[0] - b[0]) / (2.0 * d);
            assert!((slope0 - y0[1]).abs() < 1e-8, "u'(0) {slope0} vs {}", y0[1]);
            step.interpolate(t1 - d, &mut a);
            step.interpolate(t1 - 2.0 * d, &mut b);
            let slope1 = (3.0 * y1[0] - 4.0 * a[0] + b[0]) / (2.0 * d);
            assert!((slope1 - y1[1]).abs() < 1e-8, "u'(1) {slope1} vs {}", y1[1]);
            checked = true;
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(checked);
    }

    #[test]
    fn failures_map_to_their_errors() {
        let (rtol, atol) = ([1e-10], [1e-12]);
        let settings = Settings {
            rtol: &rtol,
            atol: &atol,
            h_max: 10.0,
            h_initial: 0.0,
            max_steps: 100_000,
        };
        let mut w = Dop853::new(&[0.0]);
        fn go<S, F>(_: &mut Step<'_, S, F>) -> ControlFlow<()> {
            ControlFlow::Continue(())
        }
        // y' = y², y(0) = 1 blows up at t = 1: the steps shrink with 1 − t until 0.1 h ≤ |t| uround
        let mut blowup = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0] * y[0];
        match w.solve(&mut blowup, 0.0, 2.0, &[1.0], &settings, &mut go) {
            Err(SimError::StepTooSmall { time }) => assert!((time - 1.0).abs() < 1e-6, "{time}"),
            other => panic!("expected StepTooSmall, got {other:?}"),
        }
        // a right-hand side that turns NaN
        let mut nan = |t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = if t > 0.5 { f64::NAN } else { 1.0 };
        };
        match w.solve(&mut nan, 0.0, 1.0, &[0.0], &settings, &mut go) {
            Err(SimError::NonFinite { time, field }) => {
                assert!(time <= 0.5 && field == "state", "{time} {field}")
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
        // too many steps
        let mut osc = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = (10.0 * y[0]).cos();
        let few = Settings {
            max_steps: 5,
            ..settings
        };
        match w.solve(&mut osc, 0.0, 100.0, &[0.0], &few, &mut go) {
            Err(SimError::TooManySteps { max_steps, .. }) => assert_eq!(max_steps, 5),
            other => panic!("expected TooManySteps, got {other:?}"),
        }
    }

    #[test]
    fn break_from_solout_stops_and_steps_respect_h_max() {
        // a Vec state (the N > 6 path)
        let mut f = |_t: f64, y: &Vec<f64>, dy: &mut Vec<f64>| {
            dy[0] = y[1];
            dy[1] = -y[0];
        };
        let (rtol, atol) = ([1e-6; 2], [1e-9; 2]);
        let settings = Settings {
            rtol: &rtol,
            atol: &atol,
            h_max: 0.05,
            h_initial: 0.0,
            max_steps: 100_000,
        };
        let mut w = Dop853::new(&vec![0.0; 2]);
        let mut ends = Vec::new();
        let stats = w
            .solve(&mut f, 0.0, 10.0, &vec![1.0, 0.0], &settings, &mut |step| {
                assert!(step.t() - step.t_prev() <= 0.05 * (1.0 + 1e-12));
                ends.push(step.t());
                if step.t() > 1.0 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap();
        assert_eq!(stats.accepted, ends.len());
        assert!(ends.last().unwrap() > &1.0 && ends.last().unwrap() < &1.1);
        // no dense output was asked for: 2 + 11 per step tried + 1 per accepted step
        assert_eq!(
            stats.evaluations,
            2 + 11 * (stats.accepted + stats.rejected) + stats.accepted
        );
    }
}
