//! Number, complex-number and matrix formatting for text reports.

use nalgebra::DMatrix;
use num_complex::Complex64;
use std::fmt::Write;

/// A real number with `digits` significant digits, switching to exponent form outside 1e-3..1e6.
pub fn real(x: f64, digits: usize) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{:.*e}", digits.saturating_sub(1), x)
    } else {
        // Decimals so that `digits` significant digits show, also below 1 (0.00470, not 0.00).
        let magnitude = if a == 0.0 {
            0
        } else {
            a.log10().floor() as i32
        };
        let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
        format!("{:.*}", decimals, x)
    }
}

/// `a`, `a+bi` or `a-bi`.
pub fn complex(z: Complex64, digits: usize) -> String {
    if z.im == 0.0 {
        real(z.re, digits)
    } else {
        let sign = if z.im < 0.0 { '-' } else { '+' };
        format!(
            "{}{}{}i",
            real(z.re, digits),
            sign,
            real(z.im.abs(), digits)
        )
    }
}

/// A list of complex numbers, comma separated.
pub fn complex_list(zs: &[Complex64], digits: usize) -> String {
    zs.iter()
        .map(|z| complex(*z, digits))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A matrix as aligned rows, each line prefixed by `indent`.
pub fn matrix(m: &DMatrix<f64>, digits: usize, indent: &str) -> String {
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| real(m[(i, j)], digits)).collect())
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    let mut out = String::new();
    for row in cells {
        let _ = write!(out, "{indent}[");
        for (j, c) in row.iter().enumerate() {
            let _ = write!(out, "{}{c:>width$}", if j > 0 { "  " } else { " " });
        }
        let _ = writeln!(out, " ]");
    }
    out
}

/// An error and its whole chain of sources, `outer: cause: root cause` (how the binary prints
/// errors, for messages that end up in reports and JSON). A cause whose text the message already
/// ends with (an error that quotes its source as well as chaining it) is not repeated.
pub fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let cause_text = cause.to_string();
        if !text.ends_with(&cause_text) {
            text.push_str(": ");
            text.push_str(&cause_text);
        }
        source = cause.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(real(1.51831, 4), "1.518");
        assert_eq!(real(-1070.739, 5), "-1070.7");
        assert_eq!(real(1e-7, 3), "1.00e-7");
        assert_eq!(real(f64::INFINITY, 3), "inf");
        assert_eq!(complex(Complex64::new(-2.273, -1.784), 4), "-2.273-1.784i");
        assert_eq!(real(0.0047, 3), "0.00470");
        assert_eq!(real(0.0, 3), "0.00");
    }

    #[test]
    fn an_error_is_quoted_with_its_whole_chain() {
        let inner = crate::lmi::LmiError::InvalidMargin(-1.0);
        let outer = crate::synth::SynthError::SolverSettings(inner.clone());
        assert_eq!(
            error_chain(&outer),
            format!("invalid solver settings: {inner}")
        );
        assert_eq!(error_chain(&inner), inner.to_string());
        // An error that quotes its source and chains it: the source once.
        let spec = crate::sim::SpecError::TooLong {
            field: "output_step",
            what: "output samples",
            needed: 2e6,
            max: 1_000_000,
        };
        let quoted = crate::verify::VerifyError::Spec(spec.clone());
        assert!(quoted.to_string().ends_with(&spec.to_string()));
        assert_eq!(error_chain(&quoted), quoted.to_string());
    }
}
