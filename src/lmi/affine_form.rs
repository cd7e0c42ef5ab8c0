//! Scalar affine forms `f(x) = c + Σ_k a_k x_k` in the flat vector `x` of scalar unknowns.

/// `c + Σ_k a_k x_k`, terms sorted by unknown index, no repeated index, no zero coefficient.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AffineForm {
    constant: f64,
    terms: Vec<(usize, f64)>,
}

impl AffineForm {
    /// The constant form `c`.
    pub fn constant(c: f64) -> Self {
        AffineForm {
            constant: c,
            terms: Vec::new(),
        }
    }

    /// The form `coefficient · x_index`.
    pub fn unknown(index: usize, coefficient: f64) -> Self {
        let terms = if coefficient == 0.0 {
            Vec::new()
        } else {
            vec![(index, coefficient)]
        };
        AffineForm {
            constant: 0.0,
            terms,
        }
    }

    /// `Σ_i s_i f_i` over `(s_i, f_i)` pairs, with like terms merged and cancellations dropped.
    pub fn combination<'a>(parts: impl IntoIterator<Item = (f64, &'a AffineForm)>) -> Self {
        let mut constant = 0.0;
        let mut terms = Vec::new();
        for (s, f) in parts {
            if s == 0.0 {
                continue;
            }
            constant += s * f.constant;
            terms.extend(f.terms.iter().map(|&(k, a)| (k, s * a)));
        }
        AffineForm {
            constant,
            terms: merge_sorted(terms),
        }
    }

    /// The constant part `c`.
    pub fn constant_part(&self) -> f64 {
        self.constant
    }

    /// The linear terms `(k, a_k)`, sorted by `k`.
    pub fn terms(&self) -> &[(usize, f64)] {
        &self.terms
    }

    /// True if the form has no linear terms.
    pub fn is_constant(&self) -> bool {
        self.terms.is_empty()
    }

    /// `s · f`.
    pub fn scaled(&self, s: f64) -> Self {
        AffineForm::combination([(s, self)])
    }

    /// `f + g`.
    pub fn plus(&self, other: &AffineForm) -> Self {
        AffineForm::combination([(1.0, self), (1.0, other)])
    }

    /// `f(x)`.
    pub fn evaluate(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(k, a)| a * x[k]).sum::<f64>()
    }

    /// Largest unknown index referenced, if any.
    pub fn max_index(&self) -> Option<usize> {
        self.terms.last().map(|&(k, _)| k)
    }

    /// Largest absolute value among the constant and the coefficients.
    pub fn magnitude(&self) -> f64 {
        self.terms
            .iter()
            .fold(self.constant.abs(), |m, &(_, a)| m.max(a.abs()))
    }

    /// Largest absolute difference between `self` and `other`, term by term.
    pub fn distance(&self, other: &AffineForm) -> f64 {
        AffineForm::combination([(1.0, self), (-1.0, other)]).magnitude()
    }

    /// True if the constant and every coefficient are finite.
    pub fn is_finite(&self) -> bool {
        self.constant.is_finite() && self.terms.iter().all(|&(_, a)| a.is_finite())
    }
}

/// Sorts terms by index, sums repeated indices and drops exact zeros.
fn merge_sorted(mut terms: Vec<(usize, f64)>) -> Vec<(usize, f64)> {
    terms.sort_unstable_by_key(|&(k, _)| k);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(terms.len());
    for (k, a) in terms {
        match out.last_mut() {
            Some(last) if last.0 == k => last.1 += a,
            _ => out.push((k, a)),
        }
    }
    out.retain(|&(_, a)| a != 0.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combination_merges_like_terms_and_drops_cancellations() {
        let f = AffineForm::combination([
            (1.0, &AffineForm::unknown(3, 2.0)),
            (2.0, &AffineForm::unknown(1, 1.0)),
            (-1.0, &AffineForm::unknown(3, 2.0)),
            (1.0, &AffineForm::constant(5.0)),
        ]);
        assert_eq!(f.terms(), &[(1, 2.0)]);
        assert_eq!(f.constant_part(), 5.0);
        // 5 + 2 x1 at x = [0, 4, 0, 9] is 13.
        assert_eq!(f.evaluate(&[0.0, 4.0, 0.0, 9.0]), 13.0);
    }
}
