//! Quick-look SVG plots, written by `lvsim run` next to `history.csv` and by `lvsim optimize`
//! next to `trajectory.csv`.
//!
//! The drawing works on any [`Series`] (named columns of samples plus events): a
//! [`RunResult`] of the simulator, or the optimizer's per-phase tables. A [`Group`] is one SVG
//! file with one panel per [`Signal`], all against the group's x column ([`TIME`] for every
//! plot of `lvsim run`; `lvsim optimize` adds a ground track against longitude).
//!
//! `lvsim run` writes one SVG per group of signals, each signal a panel against mission time
//! `time_s`:
//!
//! | file            | panels                                   |
//! |-----------------|------------------------------------------|
//! | `altitude.svg`  | `altitude_m`                             |
//! | `speed.svg`     | `speed_m_s` (Earth-relative)             |
//! | `mach.svg`      | `mach`                                   |
//! | `qbar.svg`      | `qbar_Pa`, linear and on a log axis      |
//! | `aero_angles.svg` | `alpha_deg`, `beta_deg`, `mu_deg` (when the run records it) |
//! | `attitude.svg`  | `roll_deg`, `pitch_deg`, `yaw_deg`       |
//! | `body_rates.svg`| `p_deg_s`, `q_deg_s`, `r_deg_s`          |
//! | `mass.svg`      | `mass_kg`                                |
//! | `thrust.svg`    | `thrust_N`                               |
//!
//! Every panel draws one curve per body: the main body (`history.csv`) and each separated body
//! (`history_<body>.csv`), in a fixed colour order, with a legend when the run has more than one
//! body (for `lvsim optimize` the bodies are the phases). Event times of all bodies are drawn as
//! thin grey vertical lines (names in the top panel) on groups whose x axis is time.
//!
//! Conventions and limits:
//! - A panel whose signal is missing or NaN in every body is left out (body rates in 3-DOF, or a
//!   signal the case does not record, for example); a file whose panels are all left out is not
//!   written.
//! - Curves break at NaN samples, and wrapped angles (roll, yaw, μ in ±180°) break where they jump
//!   by more than 180° between samples instead of drawing a vertical line across the panel.
//! - Large values are shown in scaled units chosen per panel from the largest magnitude
//!   (m → km, Pa → kPa/MPa, kg → t, N → kN/MN, m/s → km/s) so tick labels stay short; the axis
//!   label names the unit used.
//! - q̄ also gets a log-axis panel: it spans many decades (ascent max-q of tens of kPa, orbit
//!   near 1e-3 Pa, a falling booster's MPa at impact), so one body's peak would flatten the
//!   others on a linear axis. Non-positive samples are gaps on that panel.
//! - Tick labels carry the decimals the tick step needs; from 1e-4 steps on they are written in
//!   scientific notation.
//! - Long curves are decimated per segment to at most [`MAX_BUCKETS`] buckets, keeping each
//!   bucket's first, last, minimum and maximum sample (so peaks survive and the SVG stays small).
//!
//! Drawing uses the `plotters` crate's SVG backend without any font feature: text is emitted as
//! SVG `<text>` elements rendered by the viewer (no fontconfig/freetype at build or run time);
//! plotters only estimates text extents for layout.

use std::path::{Path, PathBuf};

use lvsim::sim::run::RunResult;
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Largest number of decimation buckets per curve segment (each keeps up to 4 samples).
pub const MAX_BUCKETS: usize = 1000;
/// Width of every SVG (px).
const WIDTH_PX: u32 = 1000;
/// Height of one panel (px).
const PANEL_HEIGHT_PX: u32 = 300;
/// Height of the title strip (px).
const TITLE_HEIGHT_PX: u32 = 40;
/// Jump (deg) between consecutive samples of a wrapped angle taken as a wrap, not motion.
const WRAP_JUMP_DEG: f64 = 180.0;
/// Tick labels needing this many decimal places or more are written in scientific notation.
const SCIENTIFIC_DECIMALS: usize = 4;
/// At most this many event lines are drawn (more would hide the curves).
const MAX_EVENT_LINES: usize = 24;
/// Curve colours by body index (the "tab10" palette).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Problems writing the plots.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Drawing a plot failed.
    #[error("{path}: drawing failed: {reason}")]
    Draw {
        /// SVG file.
        path: String,
        /// Why.
        reason: String,
    },
    /// Writing the SVG failed.
    #[error("{path}: {reason}")]
    Write {
        /// SVG file.
        path: String,
        /// Why.
        reason: String,
    },
}

/// Named columns of samples and the events among them: what a body's curves are drawn from.
pub trait Series {
    /// The samples of a column, `None` if there is no such column.
    fn column(&self, name: &str) -> Option<Vec<f64>>;
    /// `(time (s), name)` of the events to mark.
    fn events(&self) -> Vec<(f64, String)>;
}

impl Series for RunResult {
    fn column(&self, name: &str) -> Option<Vec<f64>> {
        RunResult::column(self, name)
    }
    fn events(&self) -> Vec<(f64, String)> {
        self.events.iter().map(|e| (e.t, e.event.clone())).collect()
    }
}

/// One body's history to plot.
#[derive(Clone, Copy)]
pub struct Body<'a> {
    /// Legend name.
    pub name: &'a str,
    /// Its samples.
    pub result: &'a dyn Series,
}

/// One panel: a signal of the run.
#[derive(Clone, Copy, Debug)]
pub struct Signal<'a> {
    /// Column name.
    pub column: &'a str,
    /// Quantity name on the y axis.
    pub label: &'a str,
    /// SI (or the column's) unit, before scaling (`-` for dimensionless).
    pub unit: &'a str,
    /// Wrapped angle in ±180°.
    pub wrapped: bool,
    /// Logarithmic y axis (non-positive samples are left out).
    pub log: bool,
}

/// The x axis of a group: a column and its axis description.
#[derive(Clone, Copy, Debug)]
pub struct XAxis<'a> {
    /// Column name.
    pub column: &'a str,
    /// Axis description.
    pub label: &'a str,
    /// Whether the column is time (event lines are drawn only then).
    pub is_time: bool,
}

/// Mission time, the x axis of every plot of `lvsim run`.
pub const TIME: XAxis<'static> = XAxis {
    column: "time_s",
    label: "time (s)",
    is_time: true,
};

/// One SVG file.
#[derive(Clone, Copy, Debug)]
pub struct Group<'a> {
    /// File name.
    pub file: &'a str,
    /// Title.
    pub title: &'a str,
    /// The x axis.
    pub x: XAxis<'a>,
    /// The panels, top to bottom.
    pub panels: &'a [Signal<'a>],
}

/// A linear-axis panel.
pub const fn sig<'a>(column: &'a str, label: &'a str, unit: &'a str) -> Signal<'a> {
    Signal {
        column,
        label,
        unit,
        wrapped: false,
        log: false,
    }
}

const fn log<'a>(column: &'a str, label: &'a str, unit: &'a str) -> Signal<'a> {
    Signal {
        column,
        label,
        unit,
        wrapped: false,
        log: true,
    }
}

/// A panel of an angle wrapped to ±180° (deg).
pub const fn wrapped<'a>(column: &'a str, label: &'a str) -> Signal<'a> {
    Signal {
        column,
        label,
        unit: "deg",
        wrapped: true,
        log: false,
    }
}

const GROUPS: [Group<'static>; 9] = [
    Group {
        file: "altitude.svg",
        title: "Altitude",
        x: TIME,
        panels: &[sig("altitude_m", "altitude", "m")],
    },
    Group {
        file: "speed.svg",
        title: "Earth-relative speed",
        x: TIME,
        panels: &[sig("speed_m_s", "speed", "m/s")],
    },
    Group {
        file: "mach.svg",
        title: "Mach number",
        x: TIME,
        panels: &[sig("mach", "Mach", "-")],
    },
    Group {
        file: "qbar.svg",
        title: "Dynamic pressure",
        x: TIME,
        panels: &[sig("qbar_Pa", "q̄", "Pa"), log("qbar_Pa", "q̄", "Pa")],
    },
    Group {
        file: "aero_angles.svg",
        title: "Aerodynamic angles",
        x: TIME,
        panels: &[
            sig("alpha_deg", "α", "deg"),
            sig("beta_deg", "β", "deg"),
            wrapped("mu_deg", "μ"),
        ],
    },
    Group {
        file: "attitude.svg",
        title: "Attitude (Euler angles of T_BN)",
        x: TIME,
        panels: &[
            wrapped("roll_deg", "roll"),
            sig("pitch_deg", "pitch", "deg"),
            wrapped("yaw_deg", "yaw"),
        ],
    },
    Group {
        file: "body_rates.svg",
        title: "Body rates (relative to inertial space)",
        x: TIME,
        panels: &[
            sig("p_deg_s", "p", "deg/s"),
            sig("q_deg_s", "q", "deg/s"),
            sig("r_deg_s", "r", "deg/s"),
        ],
    },
    Group {
        file: "mass.svg",
        title: "Mass",
        x: TIME,
        panels: &[sig("mass_kg", "mass", "kg")],
    },
    Group {
        file: "thrust.svg",
        title: "Thrust",
        x: TIME,
        panels: &[sig("thrust_N", "thrust", "N")],
    },
];

/// The unit shown for values whose largest magnitude is `max_abs`, and the factor applied.
pub fn display_unit(unit: &str, max_abs: f64) -> (&str, f64) {
    match unit {
        "m" if max_abs >= 1e4 => ("km", 1e-3),
        "m/s" if max_abs >= 1e4 => ("km/s", 1e-3),
        "Pa" if max_abs >= 1e7 => ("MPa", 1e-6),
        "Pa" if max_abs >= 1e4 => ("kPa", 1e-3),
        "kg" if max_abs >= 1e4 => ("t", 1e-3),
        "N" if max_abs >= 1e7 => ("MN", 1e-6),
        "N" if max_abs >= 1e4 => ("kN", 1e-3),
        u => (u, 1.0),
    }
}

/// Axis label `quantity (unit)`, or just `quantity` for a dimensionless one (unit `-`).
fn axis_label(quantity: &str, unit: &str) -> String {
    if unit == "-" {
        quantity.to_string()
    } else {
        format!("{quantity} ({unit})")
    }
}

/// Splits a curve into runs of finite samples; with `wrapped`, also where consecutive values
/// jump by more than [`WRAP_JUMP_DEG`].
fn segments(t: &[f64], v: &[f64], wrapped: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for (&ti, &vi) in t.iter().zip(v) {
        if !(ti.is_finite() && vi.is_finite()) {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        if wrapped
            && let Some(&(_, prev)) = cur.last()
            && (vi - prev).abs() > WRAP_JUMP_DEG
        {
            out.push(std::mem::take(&mut cur));
        }
        cur.push((ti, vi));
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Min/max decimation: at most `buckets` consecutive-index buckets, each keeping its first,
/// minimum, maximum and last sample in their original order. Short inputs are returned as is.
fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    let n = points.len();
    if buckets == 0 || n <= 4 * buckets {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * buckets);
    for b in 0..buckets {
        let lo = b * n / buckets;
        let hi = ((b + 1) * n / buckets).max(lo + 1);
        let chunk = &points[lo..hi];
        let mut i_min = 0;
        let mut i_max = 0;
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[i_min].1 {
                i_min = i;
            }
            if p.1 > chunk[i_max].1 {
                i_max = i;
            }
        }
        let mut keep = [0, i_min, i_max, chunk.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(chunk[k]);
                last = k;
            }
        }
    }
    out
}

/// Decimal places for tick labels of an axis spanning `span`.
fn tick_decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 0;
    }
    // Plotters puts at most 10 ticks on an axis, spaced by 1, 2 or 5 × 10^k: the step is at least
    // the first such value ≥ span/10. Show its one significant digit.
    let raw = span / 10.0;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade);
    (-step.log10().floor()).clamp(0.0, 6.0) as usize
}

/// Tick label of `v` with `decimals` places; from [`SCIENTIFIC_DECIMALS`] places on, in
/// scientific notation (`-4.5e-5`) so the label stays short beside the axis description.
fn format_tick(v: f64, decimals: usize) -> String {
    if decimals >= SCIENTIFIC_DECIMALS {
        return if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v:.1e}")
        };
    }
    let s = format!("{v:.decimals$}");
    // "-0", "-0.00" → "0", "0.00"
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// `(lo, hi)` padded by 5 % (or by a unit step when flat).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let d = (lo.abs() * 0.05).max(1.0);
        (lo - d, hi + d)
    }
}

/// Positive `(lo, hi)` padded by 5 % of the decades spanned (a factor 10 each way when flat).
fn log_padded(lo: f64, hi: f64) -> (f64, f64) {
    let r = (hi / lo).log10();
    if r > 0.0 {
        let f = 10f64.powf(0.05 * r);
        (lo / f, hi * f)
    } else {
        (lo / 10.0, hi * 10.0)
    }
}

/// The corner of the plot with the fewest curve samples, for the legend.
fn legend_corner(
    curves: &[Vec<Vec<(f64, f64)>>],
    x: (f64, f64),
    y: (f64, f64),
    log: bool,
) -> SeriesLabelPosition {
    // Vertical position as drawn: linear in the value, or in its logarithm on a log axis.
    let yn = |v: f64| {
        if log {
            (v / y.0).ln() / (y.1 / y.0).ln()
        } else {
            (v - y.0) / (y.1 - y.0)
        }
    };
    // Corner boxes: 35 % of the width, 30 % of the height.
    let mut count = [0usize; 4]; // UR, UL, LR, LL
    for p in curves.iter().flatten().flatten() {
        let u = (p.0 - x.0) / (x.1 - x.0);
        let w = yn(p.1);
        let right = u > 0.65;
        let left = u < 0.35;
        let top = w > 0.7;
        let bottom = w < 0.3;
        if top && right {
            count[0] += 1;
        }
        if top && left {
            count[1] += 1;
        }
        if bottom && right {
            count[2] += 1;
        }
        if bottom && left {
            count[3] += 1;
        }
    }
    let mut best = 0;
    for k in 1..4 {
        if count[k] < count[best] {
            best = k;
        }
    }
    match best {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    }
}

/// A panel ready to draw.
struct PanelData {
    label: String,
    log: bool,
    /// Per body: its curve segments (scaled), empty when the body has no finite sample.
    curves: Vec<Vec<Vec<(f64, f64)>>>,
    y: (f64, f64),
}

fn panel_data(signal: &Signal<'_>, x: &XAxis<'_>, bodies: &[Body<'_>]) -> Option<PanelData> {
    let raw: Vec<Vec<Vec<(f64, f64)>>> = bodies
        .iter()
        .map(|b| {
            match (b.result.column(x.column), b.result.column(signal.column)) {
                (Some(t), Some(v)) if signal.log => {
                    // Non-positive values have no place on a log axis: treat them as gaps.
                    let v: Vec<f64> = v
                        .into_iter()
                        .map(|y| if y > 0.0 { y } else { f64::NAN })
                        .collect();
                    segments(&t, &v, false)
                }
                (Some(t), Some(v)) => segments(&t, &v, signal.wrapped),
                _ => Vec::new(),
            }
        })
        .collect();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in raw.iter().flatten().flatten() {
        lo = lo.min(p.1);
        hi = hi.max(p.1);
    }
    if lo > hi {
        return None;
    }
    let (unit, factor) = if signal.log {
        (signal.unit, 1.0)
    } else {
        display_unit(signal.unit, lo.abs().max(hi.abs()))
    };
    let curves = raw
        .into_iter()
        .map(|body| {
            body.into_iter()
                .map(|seg| {
                    let s: Vec<(f64, f64)> =
                        seg.into_iter().map(|(t, v)| (t, v * factor)).collect();
                    decimate(&s, MAX_BUCKETS)
                })
                .collect()
        })
        .collect();
    let label = axis_label(signal.label, unit);
    Some(if signal.log {
        PanelData {
            label: format!("{label}, log scale"),
            log: true,
            curves,
            y: log_padded(lo, hi),
        }
    } else {
        PanelData {
            label,
            log: false,
            curves,
            y: padded(lo * factor, hi * factor),
        }
    })
}

/// Range of the x column over all bodies' samples.
fn x_range(bodies: &[Body<'_>], x: &XAxis<'_>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for b in bodies {
        for t in b.result.column(x.column).unwrap_or_default() {
            if t.is_finite() {
                lo = lo.min(t);
                hi = hi.max(t);
            }
        }
    }
    if lo > hi {
        return None;
    }
    if hi > lo {
        Some((lo, hi))
    } else {
        Some(padded(lo, hi))
    }
}

/// Event (time, name) of all bodies, deduplicated, in time order.
fn events(bodies: &[Body<'_>]) -> Vec<(f64, String)> {
    let mut ev: Vec<(f64, String)> = bodies
        .iter()
        .flat_map(|b| b.result.events())
        .filter(|(t, _)| t.is_finite())
        .collect();
    ev.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    ev.dedup();
    ev.truncate(MAX_EVENT_LINES);
    ev
}

type DrawResult<T> = Result<T, DrawingAreaErrorKind<std::io::Error>>;

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    panel: &PanelData,
    bodies: &[Body<'_>],
    x: (f64, f64),
    x_label: &str,
    events: &[(f64, String)],
    top: bool,
) -> DrawResult<()> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(90);
    let xd = tick_decimals(x.1 - x.0);
    let xf = move |v: &f64| format_tick(*v, xd);
    if panel.log {
        let mut chart = builder.build_cartesian_2d(x.0..x.1, (panel.y.0..panel.y.1).log_scale())?;
        let yf = |v: &f64| format!("{v:.0e}");
        draw_on(&mut chart, &xf, &yf, panel, bodies, x, x_label, events, top)
    } else {
        let mut chart = builder.build_cartesian_2d(x.0..x.1, panel.y.0..panel.y.1)?;
        let yd = tick_decimals(panel.y.1 - panel.y.0);
        let yf = move |v: &f64| format_tick(*v, yd);
        draw_on(&mut chart, &xf, &yf, panel, bodies, x, x_label, events, top)
    }
}

/// Draws mesh, event lines, curves and legend of one panel (linear or logarithmic y axis).
#[allow(clippy::too_many_arguments)]
fn draw_on<'a, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, Y>>,
    xf: &dyn Fn(&f64) -> String,
    yf: &dyn Fn(&f64) -> String,
    panel: &PanelData,
    bodies: &[Body<'_>],
    x: (f64, f64),
    x_label: &str,
    events: &[(f64, String)],
    top: bool,
) -> DrawResult<()>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(panel.label.as_str())
        .x_label_formatter(xf)
        .y_label_formatter(yf)
        .max_light_lines(4)
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(238, 238, 238))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    let grey = RGBColor(150, 150, 150);
    for (t, name) in events {
        if *t < x.0 || *t > x.1 {
            continue;
        }
        chart.draw_series(LineSeries::new(
            [(*t, panel.y.0), (*t, panel.y.1)],
            grey.stroke_width(1),
        ))?;
        if top {
            let style = ("sans-serif", 12)
                .into_font()
                .transform(FontTransform::Rotate270)
                .color(&grey);
            // Rotated text runs upwards from its anchor near the bottom of the panel; its glyphs
            // lie in the ~10 px right of the anchor. Put it beside the line: to its right, or
            // to its left in the last tenth of the time axis.
            let dx = if *t > x.0 + 0.9 * (x.1 - x.0) { -13 } else { 3 };
            let y_text = if panel.log {
                panel.y.0 * (panel.y.1 / panel.y.0).powf(0.03)
            } else {
                panel.y.0 + 0.03 * (panel.y.1 - panel.y.0)
            };
            chart.draw_series(std::iter::once(
                EmptyElement::at((*t, y_text)) + Text::new(name.clone(), (dx, 0), style),
            ))?;
        }
    }
    for (i, (body, curve)) in bodies.iter().zip(&panel.curves).enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        for (k, seg) in curve.iter().enumerate() {
            let anno =
                chart.draw_series(LineSeries::new(seg.iter().copied(), colour.stroke_width(2)))?;
            if k == 0 && bodies.len() > 1 {
                anno.label(body.name).legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 20, py)], colour.stroke_width(2))
                });
            }
        }
    }
    if bodies.len() > 1 {
        chart
            .configure_series_labels()
            .position(legend_corner(&panel.curves, x, panel.y, panel.log))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
    }
    Ok(())
}

fn render(
    group: &Group<'_>,
    panels: &[PanelData],
    bodies: &[Body<'_>],
    x: (f64, f64),
) -> DrawResult<String> {
    let mut svg = String::new();
    let n = u32::try_from(panels.len()).unwrap_or(1);
    {
        let root =
            SVGBackend::with_string(&mut svg, (WIDTH_PX, TITLE_HEIGHT_PX + n * PANEL_HEIGHT_PX))
                .into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(group.title, ("sans-serif", 22))?;
        let ev = if group.x.is_time {
            events(bodies)
        } else {
            Vec::new()
        };
        for (k, (area, panel)) in root
            .split_evenly((panels.len(), 1))
            .iter()
            .zip(panels)
            .enumerate()
        {
            draw_panel(area, panel, bodies, x, group.x.label, &ev, k == 0)?;
        }
        root.present()?;
    }
    Ok(svg)
}

/// Writes the quick-look plots of `bodies` (main body first) into `dir`; returns the files
/// written. Groups with no finite signal in any body are skipped (see the module doc).
pub fn write_plots(dir: &Path, bodies: &[Body<'_>]) -> Result<Vec<PathBuf>, PlotError> {
    write_groups(dir, &GROUPS, bodies)
}

/// Writes one SVG per group of `groups` into `dir`; returns the files written. A group whose
/// x column or every panel has no finite sample in any body is skipped.
pub fn write_groups(
    dir: &Path,
    groups: &[Group<'_>],
    bodies: &[Body<'_>],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for group in groups {
        let Some(x) = x_range(bodies, &group.x) else {
            continue;
        };
        let panels: Vec<PanelData> = group
            .panels
            .iter()
            .filter_map(|s| panel_data(s, &group.x, bodies))
            .collect();
        if panels.is_empty() {
            continue;
        }
        let path = dir.join(group.file);
        let svg = render(group, &panels, bodies, x).map_err(|e| PlotError::Draw {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        std::fs::write(&path, svg).map_err(|e| PlotError::Write {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn segments_break_at_nan_and_wraps() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let v = [170.0, 179.0, -179.0, -170.0, f64::NAN, 10.0, 20.0];
        let s = segments(&t, &v, true);
        assert_eq!(
            s,
            vec![
                vec![(0.0, 170.0), (1.0, 179.0)],
                vec![(2.0, -179.0), (3.0, -170.0)],
                vec![(5.0, 10.0), (6.0, 20.0)],
            ]
        );
        // Not wrapped: only the NaN breaks.
        assert_eq!(segments(&t, &v, false).len(), 2);
        assert!(segments(&t, &[f64::NAN; 7], false).is_empty());
    }

    #[test]
    fn units_scale_with_magnitude() {
        assert_eq!(display_unit("m", 9144.0), ("m", 1.0));
        assert_eq!(display_unit("m", 321_441.0), ("km", 1e-3));
        assert_eq!(display_unit("Pa", 42_457.0), ("kPa", 1e-3));
        assert_eq!(display_unit("Pa", 6.2e6), ("kPa", 1e-3));
        assert_eq!(display_unit("Pa", 1.2e7), ("MPa", 1e-6));
        assert_eq!(display_unit("kg", 535_970.0), ("t", 1e-3));
        assert_eq!(display_unit("kg", 2.27), ("kg", 1.0));
        assert_eq!(display_unit("N", 8.2e6), ("kN", 1e-3));
        assert_eq!(display_unit("deg", 1e5), ("deg", 1.0));
        assert_eq!(axis_label("altitude", "km"), "altitude (km)");
        assert_eq!(axis_label("Mach", "-"), "Mach");
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick_decimals(5852.0), 0);
        assert_eq!(tick_decimals(2.0), 1);
        assert_eq!(tick_decimals(0.03), 3);
        assert_eq!(tick_decimals(6.7), 0); // step 1
        assert_eq!(tick_decimals(4.95), 1); // step 0.5
        assert_eq!(tick_decimals(10.0), 0); // step 1
        assert_eq!(format_tick(-0.0001, 2), "0.00");
        assert_eq!(format_tick(-1.25, 1), "-1.2");
        assert_eq!(format_tick(300.0, 0), "300");
        assert_eq!(format_tick(0.001, 3), "0.001");
        assert_eq!(format_tick(-0.000045, 6), "-4.5e-5");
        assert_eq!(format_tick(0.0, 6), "0");
    }

    /// A synthetic result: `time_s`, `yaw_deg` (wrapping), `altitude_m`, and NaN body rates.
    fn synthetic(t_start: f64, altitude0: f64) -> RunResult {
        let mut c = lvsim::output::Catalogue::new();
        let ids: Vec<_> = ["time_s", "altitude_m", "yaw_deg", "p_deg_s"]
            .iter()
            .map(|n| c.register(n).unwrap())
            .collect();
        let mut rows = lvsim::output::Rows::for_catalogue(&c);
        for k in 0..50 {
            let t = t_start + f64::from(k);
            let mut r = rows.push();
            r.set(ids[0], t);
            r.set(ids[1], altitude0 - 100.0 * t);
            r.set(ids[2], (10.0 * t + 180.0).rem_euclid(360.0) - 180.0);
        }
        RunResult {
            catalogue: c,
            rows,
            events: vec![lvsim::sim::run::EventRecord {
                phase: "ascent".into(),
                event: "separation".into(),
                t: 20.0,
            }],
            status: lvsim::sim::run::Status::Completed,
            t_final: t_start + 49.0,
            steps: 49,
            evaluations: 196,
            branches: Vec::new(),
        }
    }

    #[test]
    fn all_nan_groups_are_skipped_and_bodies_get_a_legend() {
        let main = synthetic(0.0, 20_000.0);
        let stage = synthetic(20.0, 18_000.0);
        let dir = tempfile::tempdir().unwrap();
        let files = write_plots(
            dir.path(),
            &[
                Body {
                    name: "main",
                    result: &main,
                },
                Body {
                    name: "stage1",
                    result: &stage,
                },
            ],
        )
        .unwrap();
        let names: Vec<_> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        // Only the groups with a finite signal; body rates (all NaN) and missing columns skipped.
        assert_eq!(names, ["altitude.svg", "attitude.svg"]);
        let text = std::fs::read_to_string(dir.path().join("altitude.svg")).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let texts: Vec<String> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text().map(|t| t.trim().to_string()))
            .collect();
        for want in ["main", "stage1", "separation", "altitude (km)", "time (s)"] {
            assert!(texts.iter().any(|t| t == want), "no text {want:?}");
        }
        // Attitude has only the yaw panel; its wrap at t = 18 s splits the main curve in two.
        let text = std::fs::read_to_string(dir.path().join("attitude.svg")).unwrap();
        assert!(text.contains("yaw (deg)") && !text.contains("roll (deg)"));
        let main_segments = text
            .matches("stroke=\"#1F77B4\" stroke-width=\"2\" points")
            .count();
        assert_eq!(
            main_segments,
            2 + 1,
            "two curve segments and the legend sample"
        );
    }

    #[test]
    fn legend_goes_to_the_emptiest_corner() {
        // A rising line fills the lower left and upper right.
        let rising = vec![vec![
            (0..=100).map(|k| (f64::from(k), f64::from(k))).collect(),
        ]];
        let pos = legend_corner(&rising, (0.0, 100.0), (0.0, 100.0), false);
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
        // Points at 1..10 on a log axis 1..1e4 sit in the lower quarter: upper corner free.
        let low = vec![vec![
            (0..=100)
                .map(|k| (f64::from(k), 1.0 + 0.09 * f64::from(k)))
                .collect(),
        ]];
        let pos = legend_corner(&low, (0.0, 100.0), (1.0, 1e4), true);
        assert!(matches!(pos, SeriesLabelPosition::UpperRight));
        // Same points, linear axis 1..10: they rise across it, upper left is free.
        let pos = legend_corner(&low, (0.0, 100.0), (1.0, 10.0), false);
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Decimation keeps an in-order subset with the same first/last sample and extremes.
        #[test]
        fn decimation_keeps_extremes(
            v in prop::collection::vec(-1e6f64..1e6, 1..3000),
            buckets in 1usize..200,
        ) {
            let pts: Vec<(f64, f64)> = v.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect();
            let d = decimate(&pts, buckets);
            prop_assert!(d.len() <= pts.len());
            prop_assert!(pts.len() <= 4 * buckets || d.len() <= 4 * buckets);
            prop_assert_eq!(d.first(), pts.first());
            prop_assert_eq!(d.last(), pts.last());
            prop_assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
            for p in &d {
                prop_assert_eq!(pts[p.0 as usize], *p);
            }
            let max = |s: &[(f64, f64)]| s.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let min = |s: &[(f64, f64)]| s.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            prop_assert_eq!(max(&d), max(&pts));
            prop_assert_eq!(min(&d), min(&pts));
        }
    }
}
