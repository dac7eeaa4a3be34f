//! `decimate_min_max` keeps the extremes and the order of a series while bounding its size.

use proptest::prelude::*;
use spacearm_plot::decimate_min_max;

/// Smallest and largest y.
fn y_range(p: &[(f64, f64)]) -> (f64, f64) {
    p.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q.1), hi.max(q.1))
        })
}

#[test]
fn an_8001_point_record_keeps_its_one_sample_spike() {
    let mut p: Vec<(f64, f64)> = (0..8001)
        .map(|i| (i as f64 * 1e-3, (i as f64 * 0.027).sin()))
        .collect();
    p[4321].1 = 9.0;
    p[777].1 = -4.0;
    let d = decimate_min_max(&p, 900);
    assert!(d.len() <= 1802, "{}", d.len());
    assert!(d.contains(&p[4321]) && d.contains(&p[777]));
}

#[test]
fn a_short_or_unsorted_series_is_returned_unchanged() {
    let short: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, i as f64)).collect();
    assert_eq!(decimate_min_max(&short, 5), short);
    let unsorted: Vec<(f64, f64)> = (0..100)
        .map(|i| (((i * 37) % 100) as f64, i as f64))
        .collect();
    assert_eq!(decimate_min_max(&unsorted, 10), unsorted);
    assert_eq!(decimate_min_max(&short, 0), short);
}

proptest! {
    // 500 random series: lengths up to 5000 points, 1 to 400 columns, arbitrary y
    #![proptest_config(ProptestConfig { cases: 500, .. ProptestConfig::default() })]

    #[test]
    fn decimation_keeps_the_global_min_max_ends_and_order(
        ys in prop::collection::vec(-1e6f64..1e6, 1..5000),
        steps in prop::collection::vec(0.0f64..2.0, 5000),
        columns in 1usize..400,
    ) {
        // x_i: a random non-decreasing sequence (repeated x allowed)
        let mut x = 0.0;
        let points: Vec<(f64, f64)> = ys.iter().zip(&steps).map(|(&y, &s)| { x += s; (x, y) }).collect();
        let d = decimate_min_max(&points, columns);
        prop_assert_eq!(y_range(&d), y_range(&points));
        prop_assert!(d.len() <= points.len().max(2 * columns + 2));
        // every kept point is an input point, in input order
        let mut at = 0;
        for q in &d {
            let found = points[at..].iter().position(|p| p == q);
            prop_assert!(found.is_some(), "{:?} is not in the input after index {}", q, at);
            at += found.unwrap() + 1;
        }
        // and the line still spans the whole x range
        prop_assert_eq!(d.first(), points.first());
        prop_assert_eq!(d.last(), points.last());
    }
}
