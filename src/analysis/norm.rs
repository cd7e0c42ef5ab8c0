//! The value of a system norm: a finite number, or +∞ with the reason, or "could not be computed".
//!
//! JSON design (used by every report in this crate): a norm is written as a **number** when it is
//! finite and as **`null`** otherwise, and the sibling field `<name>_reason` carries
//! [`Norm::reason`]: `null` for a finite value, else one of `"unstable"`, `"marginal"`,
//! `"feedthrough"` (the norm is +∞) or `"numerical_failure"` (unknown). A finite number is therefore
//! never printed for an unstable or marginal loop, and `null` never hides why.

use serde::{Serialize, Serializer};

/// Why a closed-loop norm is +∞.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InfiniteReason {
    /// A pole in the open right half plane.
    Unstable,
    /// A pole on the imaginary axis (to the stability tolerance).
    Marginal,
    /// `D ≠ 0`: the impulse response has a Dirac part, so the H2 norm is infinite.
    Feedthrough,
}

/// Why a norm could not be computed although the system is stable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NumericalFailure {
    /// The eigenvalue routine (LAPACK) did not converge.
    Eigenvalues,
    /// The Lyapunov equation was singular to working precision.
    Lyapunov,
    /// `jωI − A` was singular to working precision at a test frequency.
    SingularResolvent,
    /// The singular value decomposition did not converge.
    SingularValues,
    /// `R = γ²I − DᵀD` was not positive definite.
    IndefiniteR,
    /// The γ-iteration hit its iteration cap.
    NotConverged,
}

/// A norm value. Ordering for "worst case": every finite value < `Failed` < `Infinite`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Norm {
    /// A finite value (≥ 0), written as a JSON number.
    Finite(f64),
    /// The norm is +∞, for the given reason (JSON `null`).
    Infinite(InfiniteReason),
    /// The norm could not be computed (JSON `null`, reason `"numerical_failure"`).
    Failed(NumericalFailure),
}

impl Norm {
    /// The finite value, if any.
    pub fn value(&self) -> Option<f64> {
        match self {
            Norm::Finite(v) => Some(*v),
            _ => None,
        }
    }

    /// True for [`Norm::Finite`]; false for +∞ and for a failure.
    pub fn is_finite(&self) -> bool {
        matches!(self, Norm::Finite(_))
    }

    /// The `<name>_reason` string of the JSON design: `None` when finite.
    pub fn reason(&self) -> Option<&'static str> {
        match self {
            Norm::Finite(_) => None,
            Norm::Infinite(InfiniteReason::Unstable) => Some("unstable"),
            Norm::Infinite(InfiniteReason::Marginal) => Some("marginal"),
            Norm::Infinite(InfiniteReason::Feedthrough) => Some("feedthrough"),
            Norm::Failed(_) => Some("numerical_failure"),
        }
    }

    /// A total "badness" key: finite values by size, then failures, then +∞.
    fn rank(&self) -> (u8, f64) {
        match self {
            Norm::Finite(v) => (0, *v),
            Norm::Failed(_) => (1, 0.0),
            Norm::Infinite(_) => (2, 0.0),
        }
    }

    /// True when `self` is strictly worse than `other` (see the type's ordering).
    pub fn is_worse_than(&self, other: &Norm) -> bool {
        let (a, b) = (self.rank(), other.rank());
        a.0 > b.0 || (a.0 == b.0 && a.1 > b.1)
    }
}

/// Serialises as a number when finite, `null` otherwise (pair it with a `<name>_reason` field).
impl Serialize for Norm {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self.value() {
            Some(v) => serializer.serialize_some(&v),
            None => serializer.serialize_none(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_case_ordering_and_json() {
        let small = Norm::Finite(1.0);
        let large = Norm::Finite(2.0);
        let failed = Norm::Failed(NumericalFailure::Lyapunov);
        let inf = Norm::Infinite(InfiniteReason::Unstable);
        assert!(large.is_worse_than(&small) && !small.is_worse_than(&large));
        assert!(failed.is_worse_than(&large) && inf.is_worse_than(&failed));
        assert!(!inf.is_worse_than(&Norm::Infinite(InfiniteReason::Marginal)));
        assert_eq!(serde_json::to_string(&large).unwrap(), "2.0");
        assert_eq!(serde_json::to_string(&inf).unwrap(), "null");
        assert_eq!(inf.reason(), Some("unstable"));
        assert_eq!(small.reason(), None);
    }
}

/// Which closed-loop norm a design minimises (the LMI designs and the Riccati designs alike;
/// JSON `"h2"` / `"hinf"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The H2 norm ‖T_zw‖₂ (LMI: a bound on it; Riccati: the LQR gain).
    H2,
    /// The H∞ norm ‖T_zw‖∞ (LMI: a bound γ on it; Riccati: the central gain).
    Hinf,
}
