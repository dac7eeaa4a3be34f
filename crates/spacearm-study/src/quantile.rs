//! Streaming quantiles of many streams at once: the P² algorithm for three quantiles.
//!
//! An ensemble's band needs the 5, 50 and 95 % percentiles of `ender_dx` and `ender_dy` at
//! every output sample over all runs — one stream of values per sample and signal, each value
//! arriving once per run. [`P2Bank`] estimates three quantiles of every stream with a fixed
//! state per stream (nine marker heights and positions, 108 bytes), so the memory does not grow
//! with the number of values.
//!
//! # The algorithm
//!
//! P² (Jain & Chlamtac, "The P² algorithm for dynamic calculation of quantiles and histograms
//! without storing observations", CACM 28(10), 1985) in its extension to several quantiles
//! (Raatikainen, "Simultaneous estimation of several percentiles", Simulation 49(4), 1987):
//! for quantiles p₁ < p₂ < p₃ it keeps nine markers at the probabilities
//!
//! ```text
//! m = (0, p₁/2, p₁, (p₁+p₂)/2, p₂, (p₂+p₃)/2, p₃, (1+p₃)/2, 1)
//! ```
//!
//! each with a height qᵢ (the estimate of the mᵢ-quantile) and an integer position nᵢ (its
//! rank among the N values so far; n₀ = 1, n₈ = N). A new value x increments the positions
//! of the markers above it (q₀ and q₈ follow the minimum and maximum); then every interior
//! marker whose position is at least one away from its desired position n′ᵢ = 1 + (N−1)·mᵢ
//! moves one rank toward it, its height adjusted by the piecewise-parabolic (P²) formula
//! through its neighbours, or linearly if the parabola would leave the neighbours' interval.
//! The estimates of p₁, p₂, p₃ are q₂, q₄, q₆.
//!
//! # The start
//!
//! [`P2Bank::from_values`] starts every stream from R ≥ 9 values held exactly (the first R
//! runs of an ensemble): marker i at the rank nᵢ = 1 + round(mᵢ·(R−1)) (pushed apart to be
//! strictly increasing when R < 41) with the order statistic of that rank as height. For R = 9
//! this is the published start (the first nine values, sorted); a larger R starts the markers
//! at exact order statistics instead of at nine values.
//!
//! # Determinism and accuracy
//!
//! The state after N values depends on the values and their order only, so an ensemble that
//! pushes its runs in run order gets the same estimates bit for bit on any thread count. P² is
//! an estimator: docs/ensembles-and-sweeps.md gives its measured error against the exact
//! percentiles (`ensemble_accuracy` in spacearm-bench, and the tests below on known
//! distributions).

/// The number of markers for three quantiles.
pub const MARKERS: usize = 9;

/// The marker probabilities for the quantiles `p` (increasing, in (0, 1)).
pub fn marker_probabilities(p: [f64; 3]) -> [f64; MARKERS] {
    [
        0.0,
        p[0] / 2.0,
        p[0],
        (p[0] + p[1]) / 2.0,
        p[1],
        (p[1] + p[2]) / 2.0,
        p[2],
        (1.0 + p[2]) / 2.0,
        1.0,
    ]
}

/// P² estimators of three quantiles for each of `streams` streams that receive one value each
/// per [`P2Bank::push`].
#[derive(Debug, Clone)]
pub struct P2Bank {
    /// The marker probabilities mᵢ.
    m: [f64; MARKERS],
    /// The number of values each stream has received, N.
    count: u64,
    /// Marker heights qᵢ per stream.
    heights: Vec<[f64; MARKERS]>,
    /// Marker positions nᵢ (1-based ranks) per stream.
    positions: Vec<[u32; MARKERS]>,
}

impl P2Bank {
    /// The bank whose streams have received `r` ≥ 9 values each: `fill(s, buf)` writes stream
    /// s's values (in any order) into `buf`, for s in 0..streams.
    ///
    /// # Panics
    /// If r < 9 (a bug of the caller).
    pub fn from_values(
        p: [f64; 3],
        streams: usize,
        r: usize,
        mut fill: impl FnMut(usize, &mut [f64]),
    ) -> P2Bank {
        let m = marker_probabilities(p);
        assert!(r >= MARKERS, "P² needs at least {MARKERS} values to start");
        let ranks = start_ranks(&m, r);
        let mut buf = vec![0.0; r];
        let mut heights = Vec::with_capacity(streams);
        for s in 0..streams {
            fill(s, &mut buf);
            buf.sort_by(f64::total_cmp);
            heights.push(ranks.map(|n| buf[n as usize - 1]));
        }
        P2Bank {
            m,
            count: r as u64,
            heights,
            positions: vec![ranks; streams],
        }
    }

    /// The number of values each stream has received.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Give stream s the value `x[s]`, for every stream.
    ///
    /// # Panics
    /// If `x` has not one value per stream.
    pub fn push(&mut self, x: &[f64]) {
        assert_eq!(x.len(), self.heights.len());
        self.count += 1;
        // n′ᵢ = 1 + (N − 1)·mᵢ, the same for every stream
        let nm1 = (self.count - 1) as f64;
        let desired = self.m.map(|mi| 1.0 + nm1 * mi);
        for ((q, n), &x) in self.heights.iter_mut().zip(&mut self.positions).zip(x) {
            update(q, n, x, &desired);
        }
    }

    /// The estimates of the three quantiles of stream `s`.
    pub fn quantiles(&self, s: usize) -> [f64; 3] {
        let q = &self.heights[s];
        [q[2], q[4], q[6]]
    }
}

/// The starting ranks of the markers among R sorted values: 1 + round(mᵢ·(R−1)), made
/// strictly increasing from 1 to R.
fn start_ranks(m: &[f64; MARKERS], r: usize) -> [u32; MARKERS] {
    let mut n = [0u32; MARKERS];
    for i in 0..MARKERS {
        let want = 1 + (m[i] * (r - 1) as f64).round() as usize;
        let low = if i == 0 { 1 } else { n[i - 1] as usize + 1 };
        let high = r - (MARKERS - 1 - i);
        n[i] = want.clamp(low, high) as u32;
    }
    n
}

/// One P² step of one stream: the value `x`, the desired positions `desired`.
fn update(q: &mut [f64; MARKERS], n: &mut [u32; MARKERS], x: f64, desired: &[f64; MARKERS]) {
    // the cell k with q[k] ≤ x < q[k+1]; the ends follow the minimum and maximum
    let k = if x < q[0] {
        q[0] = x;
        0
    } else if x >= q[MARKERS - 1] {
        q[MARKERS - 1] = x;
        MARKERS - 2
    } else {
        let mut k = 0;
        while x >= q[k + 1] {
            k += 1;
        }
        k
    };
    for ni in &mut n[k + 1..] {
        *ni += 1;
    }
    // move each interior marker at least one rank off its desired position by one rank
    for i in 1..MARKERS - 1 {
        let d = desired[i] - f64::from(n[i]);
        let up = d >= 1.0 && n[i + 1] - n[i] > 1;
        let down = d <= -1.0 && n[i] - n[i - 1] > 1;
        if !(up || down) {
            continue;
        }
        let s = if up { 1.0 } else { -1.0 };
        let p = parabolic(q, n, i, s);
        q[i] = if q[i - 1] < p && p < q[i + 1] {
            p
        } else {
            linear(q, n, i, up)
        };
        if up {
            n[i] += 1;
        } else {
            n[i] -= 1;
        }
    }
}

/// The P² formula: marker i's height moved by s = ±1 rank along the parabola through it and
/// its neighbours.
///
/// ```text
/// qᵢ + s/(nᵢ₊₁ − nᵢ₋₁)·[(nᵢ − nᵢ₋₁ + s)(qᵢ₊₁ − qᵢ)/(nᵢ₊₁ − nᵢ) + (nᵢ₊₁ − nᵢ − s)(qᵢ − qᵢ₋₁)/(nᵢ − nᵢ₋₁)]
/// ```
fn parabolic(q: &[f64; MARKERS], n: &[u32; MARKERS], i: usize, s: f64) -> f64 {
    let (nl, ni, nr) = (f64::from(n[i - 1]), f64::from(n[i]), f64::from(n[i + 1]));
    q[i] + s / (nr - nl)
        * ((ni - nl + s) * (q[i + 1] - q[i]) / (nr - ni)
            + (nr - ni - s) * (q[i] - q[i - 1]) / (ni - nl))
}

/// Marker i's height moved one rank toward its neighbour above (`up`) or below, linearly:
/// qᵢ ± (qᵢ₊ₛ − qᵢ)/(nᵢ₊ₛ − nᵢ).
fn linear(q: &[f64; MARKERS], n: &[u32; MARKERS], i: usize, up: bool) -> f64 {
    if up {
        q[i] + (q[i + 1] - q[i]) / f64::from(n[i + 1] - n[i])
    } else {
        q[i] - (q[i] - q[i - 1]) / f64::from(n[i] - n[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    const P: [f64; 3] = [0.05, 0.5, 0.95];

    /// A uniform draw in (0, 1).
    fn uniform(rng: &mut ChaCha8Rng) -> f64 {
        ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// The fraction of `sorted` below `x`: where an estimate lands among the exact values.
    fn rank_of(sorted: &[f64], x: f64) -> f64 {
        sorted.partition_point(|&v| v < x) as f64 / sorted.len() as f64
    }

    /// The largest rank error |rank(estimate) − p| over the three quantiles, for `n` values
    /// drawn by `draw`, started from the first `r` of them.
    fn worst_rank_error(n: usize, r: usize, draw: impl Fn(&mut ChaCha8Rng) -> f64) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let x: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
        let mut bank = P2Bank::from_values(P, 1, r, |_, b| b.copy_from_slice(&x[..r]));
        for &v in &x[r..] {
            bank.push(&[v]);
        }
        assert_eq!(bank.count(), n as u64);
        let mut sorted = x;
        sorted.sort_by(f64::total_cmp);
        let q = bank.quantiles(0);
        (0..3)
            .map(|j| (rank_of(&sorted, q[j]) - P[j]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn start_ranks_are_the_rounded_ranks_or_the_first_nine() {
        let m = marker_probabilities(P);
        assert_eq!(start_ranks(&m, 9), [1, 2, 3, 4, 5, 6, 7, 8, 9]);
        // R = 201: 1 + round(mᵢ·200)
        assert_eq!(
            start_ranks(&m, 201),
            [1, 6, 11, 56, 101, 146, 191, 196, 201]
        );
        // R = 20: pushed apart where rounding would merge them
        let n = start_ranks(&m, 20);
        assert!(
            n.windows(2).all(|w| w[0] < w[1]) && n[0] == 1 && n[8] == 20,
            "{n:?}"
        );
    }

    #[test]
    fn p2_lands_within_a_percent_of_the_rank_on_known_distributions() {
        // normal (Box–Muller), exponential (skewed) and uniform; 20 000 values each. The
        // bound: the estimate's rank among the values is within 1 % of p. (P² is an
        // estimator; the margin is what its literature reports at this N, and the measured
        // errors are printed.)
        let normal = |r: &mut ChaCha8Rng| {
            let (u, v) = (uniform(r), uniform(r));
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        let exponential = |r: &mut ChaCha8Rng| -uniform(r).ln();
        for (name, e9, e400) in [
            (
                "normal",
                worst_rank_error(20_000, 9, normal),
                worst_rank_error(20_000, 400, normal),
            ),
            (
                "exponential",
                worst_rank_error(20_000, 9, exponential),
                worst_rank_error(20_000, 400, exponential),
            ),
            (
                "uniform",
                worst_rank_error(20_000, 9, uniform),
                worst_rank_error(20_000, 400, uniform),
            ),
        ] {
            eprintln!("{name}: worst rank error {e9:.4} (start from 9), {e400:.4} (from 400)");
            assert!(e9 < 0.01 && e400 < 0.01, "{name}: {e9} {e400}");
        }
    }

    #[test]
    fn p2_of_a_warm_start_without_more_values_is_the_exact_order_statistics() {
        // 201 values 0..=200: the markers are the order statistics at the rounded ranks, so
        // the 5, 50, 95 % estimates are NumPy's linear percentiles, at the integral ranks
        // 0.05·200, 0.5·200, 0.95·200
        let v: Vec<f64> = (0..=200).map(f64::from).collect();
        let bank = P2Bank::from_values(P, 1, v.len(), |_, b| {
            b.copy_from_slice(&v);
            b.reverse();
        });
        assert_eq!(bank.quantiles(0), [10.0, 100.0, 190.0]);
    }

    #[test]
    fn p2_of_a_constant_stream_is_that_constant() {
        let mut bank = P2Bank::from_values(P, 2, 12, |_, b| b.fill(0.25));
        for _ in 0..500 {
            bank.push(&[0.25, 0.25]);
        }
        assert_eq!(bank.quantiles(1), [0.25; 3]);
    }

    #[test]
    fn p2_is_deterministic_and_the_streams_are_independent() {
        // two streams pushed together give what each gives alone
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let x: Vec<[f64; 2]> = (0..3000)
            .map(|_| [uniform(&mut rng), -uniform(&mut rng)])
            .collect();
        let head = |j: usize, b: &mut [f64]| {
            for (c, p) in b.iter_mut().zip(&x[..50]) {
                *c = p[j];
            }
        };
        let mut both = P2Bank::from_values(P, 2, 50, head);
        let mut alone = P2Bank::from_values(P, 1, 50, |_, b| head(1, b));
        for p in &x[50..] {
            both.push(p);
            alone.push(&p[1..]);
        }
        assert_eq!(both.quantiles(1), alone.quantiles(0));
        let q = both.quantiles(0);
        assert!(q[0] < q[1] && q[1] < q[2], "{q:?}");
    }
}
