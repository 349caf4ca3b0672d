//! Numbers, points and boxes as the validation messages write them.

use crate::geometry::Point;
use crate::xyz::Xyz;

/// A number for messages: plain for ordinary magnitudes, scientific for
/// very large or small ones.
pub(super) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&a) {
        // Shortest representation that round-trips, without exponent.
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A computed number for messages, rounded to 6 significant digits so that
/// round-off does not show (`0.052`, not `0.052000000000000005`).
pub(super) fn approx(v: f64) -> String {
    match format!("{v:.5e}").parse::<f64>() {
        Ok(r) => num(r),
        Err(_) => num(v),
    }
}

/// `(x, y)` or `(x, y, z)` with [`num`]'s numbers.
pub(super) fn pt(p: impl Into<Xyz>) -> String {
    let p = p.into();
    match p.z {
        None => format!("({}, {})", num(p.x), num(p.y)),
        Some(z) => format!("({}, {}, {})", num(p.x), num(p.y), num(z)),
    }
}

pub(super) fn bbox_text((lo, hi): (Point, Point)) -> String {
    format!("{}–{}", pt(lo), pt(hi))
}

/// `n` with thin groups of three digits: `50 000 000`.
pub(super) fn count_text(n: f64) -> String {
    if n == f64::INFINITY {
        return "more than 10^308".to_string();
    }
    if !(n.is_finite() && n < 1e15) {
        return format!("{n:.1e}");
    }
    let digits = format!("{}", n.round() as u64);
    let mut out = String::new();
    for (k, ch) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_for_messages() {
        assert_eq!(num(-1000.0), "-1000");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(2e11), "2e11");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(count_text(50_000_000.0), "50 000 000");
        assert_eq!(count_text(1234.0), "1 234");
        assert_eq!(count_text(999.0), "999");
    }

    #[test]
    fn computed_numbers_hide_round_off() {
        assert_eq!(approx(0.052000000000000005), "0.052");
        assert_eq!(approx(1.0 / 3.0), "0.333333");
        assert_eq!(pt((0.5, -1.0)), "(0.5, -1)");
        assert_eq!(bbox_text(((0.0, 0.0), (1.0, 2.5))), "(0, 0)–(1, 2.5)");
        assert_eq!(count_text(f64::INFINITY), "more than 10^308");
    }
}
