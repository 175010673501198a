//! Long series thinned to the columns they are drawn on: the print painter's 0.5 pt columns
//! and the window painter's pixel columns use this one function, so a figure and its screen
//! plot keep the same points.

/// The points of `points` drawn over `x` (data units) in `columns` columns: for a series
/// sorted by x, the points inside `x` and one either side (so lines run to the edges); then,
/// when more than four fall in a column on average, the first, lowest, highest and last
/// point of each column, in order. That keeps the envelope of every column and joins the
/// columns where the signal has them (a steep edge stays one continuous line). A series not
/// sorted by x (a loop) is only thinned, not cut.
pub fn thin_columns(points: &[[f64; 2]], x: [f64; 2], columns: usize) -> Vec<[f64; 2]> {
    thin_known(points, x, columns, is_sorted_by_x(points))
}

/// Whether the points' x never decreases (a time or frequency series; not a loop).
pub fn is_sorted_by_x(points: &[[f64; 2]]) -> bool {
    points.windows(2).all(|w| w[0][0] <= w[1][0])
}

/// [`thin_columns`] of points whose order is known (`sorted`: [`is_sorted_by_x`]), for a
/// painter that thins the same series every frame.
pub fn thin_known(points: &[[f64; 2]], x: [f64; 2], columns: usize, sorted: bool) -> Vec<[f64; 2]> {
    let (lo, hi) = if sorted && x[1] > x[0] {
        (
            points.partition_point(|p| p[0] < x[0]).saturating_sub(1),
            (points.partition_point(|p| p[0] <= x[1]) + 1).min(points.len()),
        )
    } else {
        (0, points.len())
    };
    let points = &points[lo..hi.max(lo)];
    let span = x[1] - x[0];
    if points.len() <= 4 * columns
        || columns == 0
        || span.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return points.to_vec();
    }
    let col = |p: &[f64; 2]| ((p[0] - x[0]) / span * columns as f64).floor() as i64;
    let mut out = Vec::with_capacity(4 * columns + 8);
    let mut k = 0;
    while k < points.len() {
        let c0 = col(&points[k]);
        let mut j = k;
        let (mut lo, mut hi) = (k, k);
        while j < points.len() && col(&points[j]) == c0 {
            if points[j][1] < points[lo][1] {
                lo = j;
            }
            if points[j][1] > points[hi][1] {
                hi = j;
            }
            j += 1;
        }
        let mut idx = [k, lo, hi, j - 1];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last {
                out.push(points[i]);
                last = i;
            }
        }
        k = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::thin_columns;

    #[test]
    fn thinning_keeps_the_envelope_and_the_ends_of_every_column() {
        // 10 000 samples of a fast sine with a step at t = 5: 100 columns.
        let pts: Vec<[f64; 2]> = (0..10_000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let step = if t >= 5.0 { 3.0 } else { 0.0 };
                [t, (t * 200.0).sin() + step]
            })
            .collect();
        let out = thin_columns(&pts, [0.0, 10.0], 100);
        assert!(out.len() <= 400 && out.len() >= 200, "{}", out.len());
        assert!(out.windows(2).all(|w| w[0][0] <= w[1][0]));
        for c in 0..100 {
            let (a, b) = (c as f64 * 0.1, (c + 1) as f64 * 0.1);
            let inside = |p: &&[f64; 2]| p[0] >= a && p[0] < b;
            let max = |v: &mut dyn Iterator<Item = f64>| v.fold(f64::MIN, f64::max);
            let full = max(&mut pts.iter().filter(inside).map(|p| p[1]));
            let kept = max(&mut out.iter().filter(inside).map(|p| p[1]));
            assert_eq!(full, kept, "column {c}");
        }
        // The step is one continuous line: the last point before it and the first after.
        assert!(out.contains(&pts[4999]) && out.contains(&pts[5000]));
        // A window in the middle: its points and one either side.
        let mid = thin_columns(&pts[..100], [pts[20][0], pts[50][0]], 1000);
        assert_eq!(mid.first(), Some(&pts[19]));
        assert_eq!(mid.last(), Some(&pts[51]));
    }
}
