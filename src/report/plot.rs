//! Hand-written SVG line plots (no plotting crate): a shaded band (an envelope `lo(t) ≤ y ≤ hi(t)`)
//! under any number of polylines, with axes, "nice" ticks, a title and a legend.
//!
//! Data coordinates map linearly to the plot area,
//! ```text
//!   px = left + (t − t_min) / (t_max − t_min) · width,   py = top + (y_max − y) / (y_max − y_min) · height
//! ```
//! with the y range padded by 5 % and widened to ±1e-12 when flat. Non-finite points are skipped
//! (they break a polyline). Optional point markers (crosses or circles) can be drawn on top, e.g.
//! for points where a curve has no value; a marker without a y value sits on the lower edge of
//! the plot area. Renders to any [`Write`].

use std::io::{self, Write};

/// One polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// CSS colour.
    pub color: String,
    /// `(t, y)` in data coordinates; a non-finite point breaks the line.
    pub points: Vec<(f64, f64)>,
}

/// A filled band between `lo` and `hi` over shared abscissae.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend text.
    pub label: String,
    /// CSS colour of the fill and outline (drawn at 30 % opacity).
    pub color: String,
    /// Abscissae, shared by `lo` and `hi`.
    pub t: Vec<f64>,
    /// Lower edge, one value per `t`.
    pub lo: Vec<f64>,
    /// Upper edge, one value per `t` (a sample with any non-finite value is left out).
    pub hi: Vec<f64>,
}

/// A complete line plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// Label of the horizontal axis (e.g. `time [s]`).
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Shaded bands, drawn under the lines.
    pub bands: Vec<Band>,
    /// Polylines, drawn over the bands.
    pub lines: Vec<Line>,
}

/// The symbol of a marker set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// An × 10 px across.
    Cross,
    /// A filled dot of radius 3.5 px.
    Circle,
}

/// Point markers; a point `(x, None)` is drawn on the lower edge of the plot area.
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// Legend text.
    pub label: String,
    /// CSS colour.
    pub color: String,
    /// The symbol drawn at every point.
    pub shape: MarkerShape,
    /// `(x, y)` in data coordinates; `None` puts the marker on the lower edge, a non-finite
    /// coordinate drops the point.
    pub points: Vec<(f64, Option<f64>)>,
}

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 420.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 55.0;

/// Ticks at multiples of 1, 2 or 5 × 10^k covering `[lo, hi]` with about `target` intervals.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || target == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn label(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

impl LinePlot {
    /// `(t_min, t_max, y_min, y_max)` over every finite point, padded (see module docs).
    fn ranges(&self, markers: &[Markers]) -> (f64, f64, f64, f64) {
        let mut t = (f64::INFINITY, f64::NEG_INFINITY);
        let mut y = (f64::INFINITY, f64::NEG_INFINITY);
        let mut add = |ti: f64, yi: f64| {
            if ti.is_finite() && yi.is_finite() {
                t = (t.0.min(ti), t.1.max(ti));
                y = (y.0.min(yi), y.1.max(yi));
            }
        };
        for b in &self.bands {
            for ((&ti, &lo), &hi) in b.t.iter().zip(&b.lo).zip(&b.hi) {
                add(ti, lo);
                add(ti, hi);
            }
        }
        for l in &self.lines {
            for &(ti, yi) in &l.points {
                add(ti, yi);
            }
        }
        let mut x_only = Vec::new();
        for m in markers {
            for &(ti, yi) in &m.points {
                match yi {
                    Some(yi) => add(ti, yi),
                    None if ti.is_finite() => x_only.push(ti),
                    None => {}
                }
            }
        }
        for ti in x_only {
            t = (t.0.min(ti), t.1.max(ti));
        }
        if y.0 > y.1 && t.0 <= t.1 {
            y = (-1.0, 1.0);
        }
        if t.0 > t.1 {
            return (0.0, 1.0, -1.0, 1.0);
        }
        if t.1 <= t.0 {
            t.1 = t.0 + 1.0;
        }
        let pad = 0.05 * (y.1 - y.0);
        let (mut y0, mut y1) = (y.0 - pad, y.1 + pad);
        if y1 - y0 < 1e-12 {
            y0 -= 1e-12;
            y1 += 1e-12;
        }
        (t.0, t.1, y0, y1)
    }

    /// Writes the plot as a standalone SVG document.
    pub fn write_svg(&self, w: &mut dyn Write) -> io::Result<()> {
        self.write_svg_with_markers(w, &[])
    }

    /// Writes the plot with `markers` drawn over the lines (listed in the legend after them).
    pub fn write_svg_with_markers(&self, w: &mut dyn Write, markers: &[Markers]) -> io::Result<()> {
        let (t0, t1, y0, y1) = self.ranges(markers);
        let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
        let px = |t: f64| LEFT + (t - t0) / (t1 - t0) * pw;
        let py = |y: f64| TOP + (y1 - y) / (y1 - y0) * ph;
        writeln!(
            w,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
        )?;
        writeln!(w, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
        writeln!(
            w,
            r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
            WIDTH / 2.0,
            escape(&self.title)
        )?;
        // Grid and ticks.
        for t in nice_ticks(t0, t1, 10) {
            let x = px(t);
            writeln!(
                w,
                r##"<line x1="{x:.2}" y1="{TOP}" x2="{x:.2}" y2="{:.2}" stroke="#e0e0e0"/>"##,
                TOP + ph
            )?;
            writeln!(
                w,
                r#"<text x="{x:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                TOP + ph + 16.0,
                label(t)
            )?;
        }
        for y in nice_ticks(y0, y1, 6) {
            let yy = py(y);
            writeln!(
                w,
                r##"<line x1="{LEFT}" y1="{yy:.2}" x2="{:.2}" y2="{yy:.2}" stroke="#e0e0e0"/>"##,
                LEFT + pw
            )?;
            writeln!(
                w,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
                LEFT - 6.0,
                yy + 4.0,
                label(y)
            )?;
        }
        writeln!(
            w,
            r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        )?;
        writeln!(
            w,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
            LEFT + pw / 2.0,
            HEIGHT - 12.0,
            escape(&self.x_label)
        )?;
        writeln!(
            w,
            r#"<text x="18" y="{:.2}" text-anchor="middle" transform="rotate(-90 18 {:.2})">{}</text>"#,
            TOP + ph / 2.0,
            TOP + ph / 2.0,
            escape(&self.y_label)
        )?;
        for b in &self.bands {
            let pts: Vec<(f64, f64, f64)> =
                b.t.iter()
                    .zip(&b.lo)
                    .zip(&b.hi)
                    .filter(|((t, lo), hi)| t.is_finite() && lo.is_finite() && hi.is_finite())
                    .map(|((&t, &lo), &hi)| (t, lo, hi))
                    .collect();
            if pts.is_empty() {
                continue;
            }
            write!(
                w,
                r#"<polygon fill="{}" fill-opacity="0.3" stroke="{}" stroke-width="0.5" points=""#,
                escape(&b.color),
                escape(&b.color)
            )?;
            for &(t, _, hi) in &pts {
                write!(w, "{:.2},{:.2} ", px(t), py(hi))?;
            }
            for &(t, lo, _) in pts.iter().rev() {
                write!(w, "{:.2},{:.2} ", px(t), py(lo))?;
            }
            writeln!(w, r#""/>"#)?;
        }
        for l in &self.lines {
            // A non-finite point ends the current polyline.
            for run in l.points.split(|(t, y)| !(t.is_finite() && y.is_finite())) {
                if run.is_empty() {
                    continue;
                }
                write!(
                    w,
                    r#"<polyline fill="none" stroke="{}" stroke-width="1.6" points=""#,
                    escape(&l.color)
                )?;
                for &(t, y) in run {
                    write!(w, "{:.2},{:.2} ", px(t), py(y))?;
                }
                writeln!(w, r#""/>"#)?;
            }
        }
        for m in markers {
            for &(t, y) in &m.points {
                let yy = match y {
                    Some(y) if y.is_finite() => py(y),
                    Some(_) => continue,
                    None => TOP + ph,
                };
                if t.is_finite() {
                    write_marker(w, m.shape, &m.color, px(t), yy)?;
                }
            }
        }
        // Legend.
        let entries = self
            .bands
            .iter()
            .map(|b| (&b.label, &b.color, Some(true)))
            .chain(self.lines.iter().map(|l| (&l.label, &l.color, Some(false))))
            .chain(markers.iter().map(|m| (&m.label, &m.color, None)));
        for (i, (text, color, filled)) in entries.enumerate() {
            let y = TOP + 14.0 + 16.0 * i as f64;
            let x = LEFT + pw - 210.0;
            if filled.is_none() {
                let m = &markers[i - self.bands.len() - self.lines.len()];
                write_marker(w, m.shape, color, x + 9.0, y - 4.0)?;
            } else if filled == Some(true) {
                writeln!(
                    w,
                    r#"<rect x="{x:.2}" y="{:.2}" width="18" height="9" fill="{}" fill-opacity="0.3"/>"#,
                    y - 8.0,
                    escape(color)
                )?;
            } else {
                writeln!(
                    w,
                    r#"<line x1="{x:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="1.6"/>"#,
                    y - 4.0,
                    x + 18.0,
                    y - 4.0,
                    escape(color)
                )?;
            }
            writeln!(
                w,
                r#"<text x="{:.2}" y="{y:.2}">{}</text>"#,
                x + 24.0,
                escape(text)
            )?;
        }
        writeln!(w, "</svg>")
    }
}

/// One marker centred at `(x, y)` in pixels.
fn write_marker(
    w: &mut dyn Write,
    shape: MarkerShape,
    color: &str,
    x: f64,
    y: f64,
) -> io::Result<()> {
    let c = escape(color);
    match shape {
        MarkerShape::Cross => writeln!(
            w,
            r#"<path class="marker" d="M{:.2},{:.2} L{:.2},{:.2} M{:.2},{:.2} L{:.2},{:.2}" stroke="{c}" stroke-width="2"/>"#,
            x - 5.0,
            y - 5.0,
            x + 5.0,
            y + 5.0,
            x - 5.0,
            y + 5.0,
            x + 5.0,
            y - 5.0
        ),
        MarkerShape::Circle => writeln!(
            w,
            r#"<circle class="marker" cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{c}"/>"#
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_are_round_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 10),
            (0..=10).map(f64::from).collect::<Vec<_>>()
        );
        let t = nice_ticks(-0.93, 0.36, 6);
        // Range 1.29 / 6 = 0.215 → the first of 0.1, 0.2, 0.5 at least that is 0.5.
        assert_eq!(t, vec![-0.5, 0.0]);
        let t = nice_ticks(0.013, 0.087, 4);
        assert!(
            t.windows(2).all(|p| ((p[1] - p[0]) - 0.02).abs() < 1e-12),
            "{t:?}"
        );
        assert!(nice_ticks(1.0, 1.0, 5).is_empty() && nice_ticks(f64::NAN, 1.0, 5).is_empty());
    }

    #[test]
    fn svg_maps_points_to_the_plot_area_and_escapes_text() {
        let plot = LinePlot {
            title: "a < b & c".into(),
            x_label: "t [s]".into(),
            y_label: "y".into(),
            bands: vec![Band {
                label: "env".into(),
                color: "blue".into(),
                t: vec![0.0, 1.0],
                lo: vec![0.0, 0.0],
                hi: vec![1.0, 1.0],
            }],
            lines: vec![Line {
                label: "nominal".into(),
                color: "black".into(),
                points: vec![(0.0, 0.0), (0.5, f64::NAN), (1.0, 1.0)],
            }],
        };
        let mut out = Vec::new();
        plot.write_svg(&mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(s.contains("a &lt; b &amp; c"));
        // y range [0, 1] padded by 0.05: y = 0 maps to TOP + (1.05/1.1)·ph.
        let ph = HEIGHT - TOP - BOTTOM;
        let y_zero = TOP + 1.05 / 1.1 * ph;
        assert!(s.contains(&format!("{:.2},{:.2}", LEFT, y_zero)), "{s}");
        // The NaN splits the nominal line into two one-point polylines.
        assert_eq!(s.matches("<polyline").count(), 2);
        assert_eq!(s.matches("<polygon").count(), 1);
    }

    #[test]
    fn markers_widen_the_range_and_sit_on_the_lower_edge_without_a_value() {
        let plot = LinePlot {
            lines: vec![Line {
                label: "g".into(),
                color: "black".into(),
                points: vec![(0.0, 1.0), (1.0, 2.0)],
            }],
            ..LinePlot::default()
        };
        let marks = [Markers {
            label: "infeasible".into(),
            color: "red".into(),
            shape: MarkerShape::Cross,
            points: vec![(2.0, None)],
        }];
        let mut out = Vec::new();
        plot.write_svg_with_markers(&mut out, &marks).unwrap();
        let s = String::from_utf8(out).unwrap();
        // x range [0, 2]: x = 2 maps to the right edge; no y: the lower edge TOP + ph.
        let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
        let (x, y) = (LEFT + pw, TOP + ph);
        assert!(
            s.contains(&format!(
                "M{:.2},{:.2} L{:.2},{:.2}",
                x - 5.0,
                y - 5.0,
                x + 5.0,
                y + 5.0
            )),
            "{s}"
        );
        // One marker in the plot, one in the legend.
        assert_eq!(s.matches(r#"class="marker""#).count(), 2);
        assert!(s.contains(">infeasible</text>"));
    }
}
