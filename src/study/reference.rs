//! The seed paper's printed numbers (Ali & Shareef, *Eng. & Tech. Journal* 36(10), 2018,
//! pp. 1110–1121), each with where it is printed. These are the only numbers of the study that
//! are not computed by the run; the summary quotes them with their source.
//!
//! The printed gains themselves are data files (`problems/paper/K_h2.csv`, `K_hinf.csv`, the
//! gains of §5 in the `u = −K x` convention), not constants here.

/// A quoted number with its source in the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quoted<T: 'static> {
    pub value: T,
    pub source: &'static str,
}

/// A pitch excursion `[min, max]` in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchRange {
    pub min_deg: f64,
    pub max_deg: f64,
}

/// Settling times in s (`None`: the paper gives none for that channel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling {
    /// One figure for every channel, when the paper gives no split.
    pub overall: Option<f64>,
    pub position: Option<f64>,
    pub yaw: Option<f64>,
    pub pitch: Option<f64>,
}

/// The paper's figures for one simulated run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRun {
    pub settling: Settling,
    pub pitch: PitchRange,
    pub source: &'static str,
}

/// Open-loop eigenvalues `{0, 0, −10.9719, 10.9719, 0, 0}`: the unstable pole.
pub const OPEN_LOOP_POLE: Quoted<f64> = Quoted {
    value: 10.9719,
    source: "§5, first paragraph (\"eigenvalues of the uncontrolled system\")",
};

/// Closed-loop eigenvalues of the printed H2 gain, `[re, im]`.
pub const H2_CLOSED_LOOP: Quoted<[[f64; 2]; 6]> = Quoted {
    value: [
        [-2.273, 1.784],
        [-2.273, -1.784],
        [-1.395, 0.0],
        [-1.0, 0.0],
        [-1070.739, 0.0],
        [-733.323, 0.0],
    ],
    source: "§5, after the H2 gain (eq. 21)",
};

/// Closed-loop eigenvalues of the printed H∞ gain K_c, `[re, im]`.
pub const HINF_CLOSED_LOOP: Quoted<[[f64; 2]; 6]> = Quoted {
    value: [
        [-23.66, 0.0],
        [-5.279, 0.0],
        [-0.97, 0.403],
        [-0.97, -0.403],
        [-12.746, 0.0],
        [-1.003, 0.0],
    ],
    source: "§5, after the H∞ gains K_c, K_d",
};

/// Stabilisation from x0 = [0.1 m, 2.865° yaw, 0.573° pitch] with the H2 gain: "stability
/// within 4 seconds" (no per-channel split), pitch −0.92 … 0.35°.
pub const STABILIZE_H2: PaperRun = PaperRun {
    settling: Settling {
        overall: Some(4.0),
        position: None,
        yaw: None,
        pitch: None,
    },
    pitch: PitchRange {
        min_deg: -0.92,
        max_deg: 0.35,
    },
    source: "§5 and Fig. 8",
};

/// Stabilisation with the H∞ gain: position 5 s, pitch 4 s, yaw 4 s, pitch −0.47 … 0.1°.
pub const STABILIZE_HINF: PaperRun = PaperRun {
    settling: Settling {
        overall: None,
        position: Some(5.0),
        yaw: Some(4.0),
        pitch: Some(4.0),
    },
    pitch: PitchRange {
        min_deg: -0.47,
        max_deg: 0.1,
    },
    source: "§5 and Fig. 10",
};

/// Position tracking with the H∞ gain: t_s = 5 s (position), 5 s (yaw), 6.5 s (pitch), pitch
/// −1.073 … 3.955°. The reference itself is not stated.
pub const TRACK_HINF: PaperRun = PaperRun {
    settling: Settling {
        overall: None,
        position: Some(5.0),
        yaw: Some(5.0),
        pitch: Some(6.5),
    },
    pitch: PitchRange {
        min_deg: -1.073,
        max_deg: 3.955,
    },
    source: "§5 and Fig. 11",
};

/// The paper claims robustness to parameter changes (Fig. 12) without stating their size; the
/// ±10 % box of docs/twip_model.md (`problems/twip_paper_10pct.toml`) is the one compared against.
pub const ROBUST_BOX: Quoted<f64> = Quoted {
    value: 0.10,
    source: "not stated in the paper (Fig. 12 shows \"parameters changes\"); ±10 % per docs/twip_model.md",
};

/// The paper gives no torque limit, only "within the allowed range of input torque".
pub const TORQUE_LIMIT: &str =
    "not stated (\"within the allowed range of input torque\", §5); verify's default 0.5 is our assumption";
