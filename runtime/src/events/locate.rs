//! Locating a crossing inside a bracket: the Illinois method (regula falsi whose retained end
//! has its value halved when the same end survives twice), with a bisection whenever three
//! steps have not halved the bracket.
//!
//! The function may be any real function of time; only its sign matters for the result, so a
//! discontinuous or flat function still converges (by bisection).

/// Width of the final bracket: 1e-12 s, or four units in the last place of `t` where those
/// are wider (beyond about 1,100 s; at an hour they are 1.8e-12 s).
pub(crate) const ABSOLUTE_WIDTH: f64 = 1e-12;

/// More than enough halvings to shrink any finite bracket to the width (2¹⁰⁰⁰ > any ratio of
/// `f64` times), so the limit only guards against a logic error.
const MAX_ITERATIONS: u32 = 2_000;

/// The widest final bracket around `t`.
pub(crate) fn width_at(t: f64) -> f64 {
    let magnitude = t.abs();
    let ulp = f64::from_bits(magnitude.to_bits() + 1) - magnitude;
    ABSOLUTE_WIDTH.max(4.0 * ulp)
}

/// Shrink `(a, b]` with `value(a) = fa <= 0 < fb = value(b)` until it is at most
/// [`width_at`] wide (or cannot be split in `f64`), keeping `value <= 0` at its left end and
/// `> 0` at its right end; returns the right end. `value` is called at interior points only.
pub(crate) fn locate<E>(
    left: (f64, f64),
    right: (f64, f64),
    value: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, E> {
    locate_within(left, right, 0.0, value)
}

/// [`locate`] to a final bracket of at most `min_width` (or [`width_at`] where that is
/// wider): for a point whose position matters less than the value there, such as a root
/// function's turning point.
pub(crate) fn locate_within<E>(
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    min_width: f64,
    mut value: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, E> {
    debug_assert!(a < b && fa <= 0.0 && fb > 0.0);
    let final_width = |t: f64| min_width.max(width_at(t));
    // Which end the last step replaced (-1 left, +1 right), for the Illinois halving.
    let mut last_side = 0;
    // The widths before the last three steps, to detect a bracket that does not shrink.
    let mut previous_widths = [f64::INFINITY; 3];
    for _ in 0..MAX_ITERATIONS {
        let width = b - a;
        if width <= final_width(b) {
            break;
        }
        let midpoint = a + 0.5 * width;
        let secant = b - fb * (width / (fb - fa));
        // Regula falsi while it halves the bracket at least every third step; otherwise
        // (or when the secant leaves the bracket, e.g. for infinite values) bisect.
        let is_stalled = width > 0.5 * previous_widths[0];
        let tolerance = final_width(b);
        let c = if !is_stalled && secant > a && secant < b {
            // A secant point within half the final width of an end (typically: the end is the
            // root itself) would shrink the bracket by almost nothing; half the width away it
            // either ends the search or moves the far end past the root.
            secant.clamp(a + 0.5 * tolerance, b - 0.5 * tolerance)
        } else {
            midpoint
        };
        if !(c > a && c < b) {
            // No f64 between a and b.
            break;
        }
        previous_widths = if is_stalled {
            [f64::INFINITY; 3]
        } else {
            [previous_widths[1], previous_widths[2], width]
        };
        let fc = value(c)?;
        if fc > 0.0 {
            b = c;
            fb = fc;
            if last_side == 1 {
                fa *= 0.5;
            }
            last_side = 1;
        } else {
            a = c;
            fa = fc;
            if last_side == -1 {
                fb *= 0.5;
            }
            last_side = -1;
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn located(a: f64, b: f64, f: impl Fn(f64) -> f64) -> (f64, u32) {
        let mut calls = 0;
        let t = locate::<()>((a, f(a)), (b, f(b)), |t| {
            calls += 1;
            Ok(f(t))
        })
        .expect("no error");
        (t, calls)
    }

    #[test]
    fn smooth_root_is_found_to_the_width_from_the_right() {
        let root = 2.0_f64.ln();
        let (t, calls) = located(0.0, 1.0, |t| t.exp() - 2.0);
        assert!(t >= root && t - root <= width_at(root), "t = {t}");
        assert!(calls < 15, "{calls} evaluations");
    }

    #[test]
    fn a_step_function_is_bisected() {
        let (t, calls) = located(0.0, 1.0, |t| if t > 0.3 { 1.0 } else { -1.0 });
        assert!(t > 0.3 && t - 0.3 <= width_at(0.3), "t = {t}");
        // log2(1 / 1e-12) = 40 halvings, plus the secant steps before each bisection.
        assert!(calls <= 60, "{calls} evaluations");
    }

    #[test]
    fn zero_at_the_left_end_still_converges() {
        let (t, _) = located(1.0, 2.0, |t| (t - 1.0).powi(3));
        assert!(t > 1.0 && t - 1.0 <= width_at(1.0), "t = {t}");
    }

    #[test]
    fn large_times_are_located_to_a_few_units_in_the_last_place() {
        // An hour into a work cycle the bracket still closes to 4 ulp = 1.8e-12 s.
        let root = 3600.0 + 0.123;
        let (t, _) = located(3600.0, 3601.0, |t| t - root);
        assert!(t >= root && t - root <= 2e-12, "t = {t}");
        // At 1e6 s the spacing of f64 itself is 1.2e-10 s.
        let root = 1e6 + 0.123;
        let (t, _) = located(1e6, 1e6 + 1.0, |t| t - root);
        assert!(t >= root && t - root <= 4.0 * 1.17e-10, "t = {t}");
    }
}
