//! Which rows of a long trajectory the page embeds: at most a cap, spread evenly in time, and
//! always the first and last row, both rows of every event instant (`emtm run` writes an
//! instant twice, before and after) and the rows around each logged firing, so that no
//! switch of the time diagram is smoothed away.

/// Indices into `times` (non-decreasing), ascending and distinct: every row if there are at
/// most `cap`, else the kept rows above plus evenly spaced ones, `cap` in all unless the
/// kept rows alone are more.
pub fn rows(times: &[f64], events: &[f64], cap: usize) -> Vec<usize> {
    let n = times.len();
    if n <= cap.max(2) {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    for i in 1..n {
        if times[i] == times[i - 1] {
            keep[i] = true;
            keep[i - 1] = true;
        }
    }
    for &t in events {
        // The last row at or before the firing and the first at or after it.
        let after = times.partition_point(|&x| x < t);
        if after < n {
            keep[after] = true;
        }
        let before = times.partition_point(|&x| x <= t);
        if before > 0 {
            keep[before - 1] = true;
        }
    }
    let kept = keep.iter().filter(|&&k| k).count();
    let budget = cap.saturating_sub(kept);
    if budget > 0 {
        let (t0, t1) = (times[0], times[n - 1]);
        let mut added = 0;
        // Evenly spaced targets; each takes the first row at or after it not yet kept, so
        // the count stays within the budget.
        for k in 1..=budget {
            let target = t0 + (t1 - t0) * k as f64 / (budget + 1) as f64;
            let mut i = times.partition_point(|&x| x < target).min(n - 1);
            while i < n && keep[i] {
                i += 1;
            }
            if i < n {
                keep[i] = true;
                added += 1;
            }
            if added == budget {
                break;
            }
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::rows;

    #[test]
    fn view_decimation_keeps_short_runs_whole() {
        let times: Vec<f64> = (0..10).map(f64::from).collect();
        assert_eq!(rows(&times, &[], 10), (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn view_decimation_caps_frames_and_keeps_event_instants_and_ends() {
        // 0, 0.001, …, 10 s with an event instant (two rows at 4.0005 s) and a logged firing
        // at 7.3 s between rows.
        let mut times: Vec<f64> = (0..=10_000).map(|i| f64::from(i) * 1e-3).collect();
        times.insert(4001, 4.0005);
        times.insert(4001, 4.0005);
        let kept = rows(&times, &[7.3004], 500);
        assert_eq!(kept.len(), 500);
        assert!(kept.windows(2).all(|w| w[0] < w[1]), "ascending, distinct");
        assert_eq!(kept[0], 0);
        assert_eq!(*kept.last().expect("rows"), times.len() - 1);
        assert!(
            kept.contains(&4001) && kept.contains(&4002),
            "both rows of the instant"
        );
        let t: Vec<f64> = kept.iter().map(|&i| times[i]).collect();
        assert!(t.iter().any(|&x| (x - 7.300).abs() < 1e-12));
        assert!(t.iter().any(|&x| (x - 7.301).abs() < 1e-12));
        // Evenly spread: no gap between kept rows is more than twice the mean spacing
        // (10 s / 499 gaps ≈ 20 ms).
        let widest = t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(widest < 2.0 * 10.0 / 499.0, "widest gap {widest} s");
    }
}
