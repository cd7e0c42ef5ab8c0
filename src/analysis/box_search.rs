//! Multi-start local maximisation of a function of δ over the parameter box: the lower bounds of
//! the worst-case analysis.
//!
//! Every value this search returns is the function evaluated at a point of the box, so it is a
//! true lower bound on the maximum whatever the search misses. The search is deterministic for
//! a given seed.
//!
//! **Starts** ([`start_points`]): the vertices (all of them up to [`MAX_VERTEX_STARTS`], else that
//! many seeded random vertices), the centre, the centres of the 2p faces, the edge midpoints
//! when there are at most [`MAX_EDGE_MIDPOINT_PARAMETERS`] parameters, and N points of a seeded
//! Halton sequence (bases the first p primes, Cranley–Patterson shifted by a seeded ChaCha8
//! vector). All starts are evaluated; local ascents run from the best `ascents` of them.
//!
//! **Ascent** (in box coordinates `t ∈ [0, 1]^p`, `δ = lo + t (hi − lo)`): projected gradient
//! steps along the normalised projected gradient with step doubling on success and halving on
//! failure (sufficient increase 1e-4 · gᵀΔt), until the step is below 1e-10; the gradient is the
//! function's own (the eigenvalue derivative, see `src/analysis/worst_case.rs`) or forward
//! differences with step 1e-7. Then a compass (pattern) search polishes the point — the
//! function may be non-smooth where eigenvalues coalesce or two frequency peaks compete:
//! ±h along every coordinate, h from 1e-3 halving to 1e-9, moving on every strict increase.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::time::Instant;

/// Above this many vertices the starts include this many seeded random vertices instead of all.
pub const MAX_VERTEX_STARTS: u64 = 4096;
/// Edge midpoints are starts only up to this many parameters (`p 2^(p−1)` of them).
pub const MAX_EDGE_MIDPOINT_PARAMETERS: usize = 6;

/// A function value with, optionally, its gradient in δ.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The value (NaN: could not be evaluated; treated as −∞ by the search).
    pub value: f64,
    /// `∂f/∂δ_j`, when known.
    pub gradient: Option<Vec<f64>>,
}

/// Settings of one search.
#[derive(Debug, Clone)]
pub struct SearchSettings {
    /// Number of quasi-random (Halton) starts.
    pub quasi_random: usize,
    /// Seed of the Halton shift and of the vertex sample.
    pub seed: u64,
    /// Local ascents from the best starts.
    pub ascents: usize,
    /// Most gradient steps per ascent.
    pub max_steps: usize,
    /// Polish every ascent by compass search.
    pub polish: bool,
    /// No new evaluation after this instant (the best point so far is returned).
    pub deadline: Option<Instant>,
}

/// The best point found.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// The largest value found (`−∞` if nothing could be evaluated).
    pub value: f64,
    /// Where (in the box).
    pub delta: Vec<f64>,
    /// Number of starting points evaluated.
    pub starts: usize,
    /// Number of local ascents run.
    pub ascents: usize,
    /// Number of function evaluations.
    pub evaluations: usize,
    /// Whether the deadline cut the search short.
    pub deadline_hit: bool,
}

/// The first primes, the Halton bases (one per parameter; at most 63 parameters).
const PRIMES: [u64; 63] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97,
    101, 103, 107, 109, 113, 127, 131, 137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193,
    197, 199, 211, 223, 227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307,
];

/// The radical inverse of `i` in base `b`: the digits of i mirrored about the radix point.
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0 / b as f64);
    while i > 0 {
        value += (i % b) as f64 * scale;
        i /= b;
        scale /= b as f64;
    }
    value
}

/// Points `1..=count` of the p-dimensional Halton sequence in `[0, 1)^p`, each coordinate shifted
/// modulo 1 by a seeded uniform offset (Cranley–Patterson rotation).
pub fn halton(p: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let shift: Vec<f64> = (0..p).map(|_| rng.gen_range(0.0..1.0)).collect();
    (1..=count as u64)
        .map(|i| {
            (0..p)
                .map(|j| (radical_inverse(i, PRIMES[j % PRIMES.len()]) + shift[j]).fract())
                .collect()
        })
        .collect()
}

/// The starting points in box coordinates `t ∈ [0, 1]^p` (module docs), vertices first.
pub fn start_points(p: usize, quasi_random: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    let vertex = |i: u64| -> Vec<f64> { (0..p).map(|j| ((i >> j) & 1) as f64).collect() };
    let count = 1u64 << p.min(63);
    if count <= MAX_VERTEX_STARTS {
        out.extend((0..count).map(vertex));
    } else {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed0f_7e57);
        out.extend((0..MAX_VERTEX_STARTS).map(|_| vertex(rng.gen_range(0..count))));
    }
    out.push(vec![0.5; p]);
    for j in 0..p {
        for end in [0.0, 1.0] {
            let mut t = vec![0.5; p];
            t[j] = end;
            out.push(t);
        }
    }
    if (2..=MAX_EDGE_MIDPOINT_PARAMETERS).contains(&p) {
        for j in 0..p {
            for i in 0..count {
                if (i >> j) & 1 == 0 {
                    let mut t = vertex(i);
                    t[j] = 0.5;
                    out.push(t);
                }
            }
        }
    }
    out.extend(halton(p, quasi_random, seed));
    out
}

struct Space<'a> {
    lo: &'a [f64],
    hi: &'a [f64],
}

impl Space<'_> {
    fn delta(&self, t: &[f64]) -> Vec<f64> {
        t.iter()
            .zip(self.lo.iter().zip(self.hi))
            .map(|(t, (l, h))| if *t >= 1.0 { *h } else { l + t * (h - l) })
            .collect()
    }
    fn width(&self, j: usize) -> f64 {
        self.hi[j] - self.lo[j]
    }
}

fn value_of(e: &Evaluation) -> f64 {
    if e.value.is_nan() {
        f64::NEG_INFINITY
    } else {
        e.value
    }
}

/// Maximises `f` over the box `[lo, hi]` from the starts of [`start_points`] (module docs).
pub fn maximize<F>(lo: &[f64], hi: &[f64], f: &F, settings: &SearchSettings) -> SearchResult
where
    F: Fn(&[f64]) -> Evaluation + Sync,
{
    let p = lo.len();
    let space = Space { lo, hi };
    let expired = || settings.deadline.is_some_and(|d| Instant::now() >= d);
    let starts = start_points(p, settings.quasi_random, settings.seed);
    let evaluated: Vec<Option<(f64, Vec<f64>)>> = starts
        .par_iter()
        .map(|t| {
            if expired() {
                return None;
            }
            Some((value_of(&f(&space.delta(t))), t.clone()))
        })
        .collect();
    let mut deadline_hit = evaluated.iter().any(Option::is_none);
    let mut ranked: Vec<(f64, Vec<f64>)> = evaluated.into_iter().flatten().collect();
    let mut evaluations = ranked.len();
    // Best first; ties keep the start order (vertices first).
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best = ranked
        .first()
        .cloned()
        .unwrap_or((f64::NEG_INFINITY, vec![0.5; p]));
    let mut ascents = 0;
    if best.0 < f64::INFINITY && p > 0 {
        let chosen: Vec<&(f64, Vec<f64>)> = ranked
            .iter()
            .filter(|(v, _)| v.is_finite())
            .take(settings.ascents)
            .collect();
        ascents = chosen.len();
        let climbed: Vec<Ascent> = chosen
            .par_iter()
            .map(|(v, t)| ascend(&space, f, *v, t.clone(), settings, &expired))
            .collect();
        for a in climbed {
            evaluations += a.evaluations;
            deadline_hit |= a.deadline_hit;
            if a.value > best.0 {
                best = (a.value, a.t);
            }
        }
    }
    SearchResult {
        value: best.0,
        delta: space.delta(&best.1),
        starts: starts.len(),
        ascents,
        evaluations,
        deadline_hit,
    }
}

struct Ascent {
    value: f64,
    t: Vec<f64>,
    evaluations: usize,
    deadline_hit: bool,
}

fn ascend<F>(
    space: &Space,
    f: &F,
    value: f64,
    t: Vec<f64>,
    settings: &SearchSettings,
    expired: &dyn Fn() -> bool,
) -> Ascent
where
    F: Fn(&[f64]) -> Evaluation + Sync,
{
    let p = t.len();
    let mut cur = Ascent {
        value,
        t,
        evaluations: 0,
        deadline_hit: false,
    };
    let eval = |t: &[f64], count: &mut usize| -> Evaluation {
        *count += 1;
        f(&space.delta(t))
    };
    let clamp = |v: f64| v.clamp(0.0, 1.0);
    let mut step = 0.1;
    let mut gradient: Option<Vec<f64>> = None;
    for _ in 0..settings.max_steps {
        if expired() {
            cur.deadline_hit = true;
            return cur;
        }
        // The gradient in t (∂f/∂t_j = w_j ∂f/∂δ_j), from the function or forward differences.
        let g: Vec<f64> = match gradient.take() {
            Some(g) => g,
            None => {
                let e = eval(&cur.t, &mut cur.evaluations);
                match e.gradient {
                    Some(g) => g
                        .iter()
                        .enumerate()
                        .map(|(j, gj)| gj * space.width(j))
                        .collect(),
                    None => {
                        let h = 1e-7;
                        (0..p)
                            .map(|j| {
                                let mut s = cur.t.clone();
                                let sign = if s[j] + h <= 1.0 { 1.0 } else { -1.0 };
                                s[j] += sign * h;
                                let v = value_of(&eval(&s, &mut cur.evaluations));
                                sign * (v - cur.value) / h
                            })
                            .collect()
                    }
                }
            }
        };
        // Project: no component that pushes out of the box at an active bound.
        let g: Vec<f64> = g
            .iter()
            .zip(&cur.t)
            .map(|(&gj, &tj)| {
                if !gj.is_finite() || (tj <= 0.0 && gj < 0.0) || (tj >= 1.0 && gj > 0.0) {
                    0.0
                } else {
                    gj
                }
            })
            .collect();
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm > 0.0) {
            break;
        }
        let mut moved = false;
        while step >= 1e-10 {
            let next: Vec<f64> = cur
                .t
                .iter()
                .zip(&g)
                .map(|(t, gj)| clamp(t + step * gj / norm))
                .collect();
            let increase: f64 = next
                .iter()
                .zip(&cur.t)
                .zip(&g)
                .map(|((a, b), gj)| (a - b) * gj)
                .sum();
            let e = eval(&next, &mut cur.evaluations);
            let v = value_of(&e);
            if v > cur.value + 1e-4 * increase.max(0.0) && v > cur.value {
                cur.value = v;
                cur.t = next;
                gradient = e.gradient.map(|g| {
                    g.iter()
                        .enumerate()
                        .map(|(j, gj)| gj * space.width(j))
                        .collect()
                });
                step = (step * 2.0).min(1.0);
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved || cur.value == f64::INFINITY {
            break;
        }
    }
    if settings.polish && cur.value < f64::INFINITY {
        let mut h = 1e-3;
        while h >= 1e-9 {
            if expired() {
                cur.deadline_hit = true;
                return cur;
            }
            let mut improved = false;
            for j in 0..p {
                for sign in [1.0, -1.0] {
                    let mut s = cur.t.clone();
                    s[j] = clamp(s[j] + sign * h);
                    if s[j] == cur.t[j] {
                        continue;
                    }
                    let v = value_of(&eval(&s, &mut cur.evaluations));
                    if v > cur.value {
                        cur.value = v;
                        cur.t = s;
                        improved = true;
                    }
                }
            }
            if !improved {
                h *= 0.5;
            }
        }
    }
    cur
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halton_points_are_seeded_and_in_the_unit_cube() {
        let a = halton(3, 50, 7);
        assert_eq!(a, halton(3, 50, 7));
        assert_ne!(a, halton(3, 50, 8));
        assert!(a.iter().flatten().all(|v| (0.0..1.0).contains(v)));
        // Unshifted base-2 radical inverses: 1 → 1/2, 2 → 1/4, 3 → 3/4, 6 → 3/8.
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(3, 2), 0.75);
        assert_eq!(radical_inverse(6, 2), 0.375);
        assert!((radical_inverse(5, 3) - (2.0 / 3.0 + 1.0 / 9.0)).abs() < 1e-15);
    }

    #[test]
    fn start_points_hold_vertices_centre_faces_edges_and_halton() {
        // p = 2: 4 vertices, centre, 4 face centres, 4 edge midpoints, 5 Halton points.
        let s = start_points(2, 5, 0);
        assert_eq!(s.len(), 4 + 1 + 4 + 4 + 5);
        assert_eq!(s[3], vec![1.0, 1.0]);
        assert_eq!(s[4], vec![0.5, 0.5]);
    }

    /// f(δ) = −(δ₁ − 0.3)² − |δ₂ + 0.2| on [−1, 1]²: smooth in δ₁, a kink in δ₂, maximum 0 at
    /// (0.3, −0.2) in the interior; no vertex or face centre is near it.
    #[test]
    fn ascent_and_polish_reach_an_interior_kinked_maximum() {
        let f = |d: &[f64]| Evaluation {
            value: -(d[0] - 0.3).powi(2) - (d[1] + 0.2).abs(),
            gradient: None,
        };
        let settings = SearchSettings {
            quasi_random: 0,
            seed: 0,
            ascents: 4,
            max_steps: 200,
            polish: true,
            deadline: None,
        };
        let r = maximize(&[-1.0, -1.0], &[1.0, 1.0], &f, &settings);
        assert!(r.value > -1e-7, "{r:?}");
        assert!(
            (r.delta[0] - 0.3).abs() < 1e-3 && (r.delta[1] + 0.2).abs() < 1e-7,
            "{r:?}"
        );
    }
}
