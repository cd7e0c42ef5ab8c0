//! JSON shapes shared by the analysis reports (docs/contracts.md#json-output): a complex number is a `[re, im]` pair and
//! a float that is not finite (e.g. the spectral abscissa −∞ of a 0-state system) is `null`.
//! Norms follow the number-or-null plus `<name>_reason` design of [`super::norm`].

use num_complex::Complex64;
use serde::ser::SerializeSeq;
use serde::Serializer;

/// `a + bi` → `[a, b]`.
pub fn complex_pair<S: Serializer>(z: &Complex64, serializer: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&[z.re, z.im], serializer)
}

/// A list of complex numbers → a list of `[re, im]` pairs.
pub fn complex_pairs<S: Serializer>(zs: &[Complex64], serializer: S) -> Result<S::Ok, S::Error> {
    let mut seq = serializer.serialize_seq(Some(zs.len()))?;
    for z in zs {
        seq.serialize_element(&[z.re, z.im])?;
    }
    seq.end()
}

/// A finite float as a number, anything else as `null`.
pub fn finite_or_null<S: Serializer>(v: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        serializer.serialize_some(v)
    } else {
        serializer.serialize_none()
    }
}
