//! The Frobenius norm without overflow: `‖M‖_F = s · ‖M / s‖_F` with `s = max_ij |m_ij|`.
//!
//! The plain `√Σ m_ij²` overflows to +∞ once an entry exceeds about 1.3e154 (its square passes
//! `f64::MAX`), although `‖M‖_F ≤ √(rows·cols) · s` is representable for every finite M up to
//! about `f64::MAX / √(rows·cols)`; it also underflows to 0 below about 1e-162. A tolerance or a
//! scaling built on an overflowed norm is +∞ or NaN. Dividing by s first keeps every square in
//! [0, 1].

use nalgebra::DMatrix;

/// `‖m‖_F`, computed as `s · ‖m / s‖_F` with `s = max |m_ij|` (0 for a zero or empty matrix; NaN or
/// +∞ when an entry is).
pub fn frobenius(m: &DMatrix<f64>) -> f64 {
    if m.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let s = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    if s == 0.0 || s.is_infinite() {
        return s;
    }
    s * m.iter().map(|v| (v / s) * (v / s)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_and_small_entries_neither_overflow_nor_underflow() {
        // [[3, 4]] has norm 5 at every scale 10^k representable with its square root factor.
        for k in [-300, -200, -160, 0, 160, 200, 300] {
            let s = 10f64.powi(k);
            let m = DMatrix::from_row_slice(1, 2, &[3.0 * s, -4.0 * s]);
            let got = frobenius(&m);
            assert!(
                (got - 5.0 * s).abs() <= 4.0 * f64::EPSILON * 5.0 * s,
                "{k}: {got}"
            );
        }
        assert_eq!(frobenius(&DMatrix::zeros(2, 3)), 0.0);
        assert_eq!(frobenius(&DMatrix::zeros(0, 0)), 0.0);
        let mut bad = DMatrix::from_element(2, 2, 1.0);
        bad[(1, 0)] = f64::INFINITY;
        assert_eq!(frobenius(&bad), f64::INFINITY);
        bad[(1, 0)] = f64::NAN;
        assert!(frobenius(&bad).is_nan());
    }
}
