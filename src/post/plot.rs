//! PNG plots of railfe results: a [`Figure`] of stacked [`Panel`]s (series, reference lines,
//! markers) drawn by [`draw`]; histories against time; generic x-y figures. The figures every
//! run writes are built in `post::figures`.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`assets/fonts/`, Bitstream Vera
//! licence beside it) and registered with plotters' `ab_glyph` backend, so no system font,
//! fontconfig or freetype is needed.
//!
//! Histories may hold 100 000 rows; a plot is about 1 100 pixels wide. Each series is
//! decimated to the minimum and maximum of every pixel column ([`decimate_min_max`]) before
//! drawing: the picture is the same as with every sample, an impact peak one sample wide
//! survives, and drawing costs the same for any history length.
//!
//! Column selection ([`plot_columns`]): a name given exactly selects that column; otherwise it
//! selects every column whose name starts with it, so `CFN:` selects all contact-force
//! columns and `U2` all vertical displacements. Columns measuring the same quantity share a
//! panel; different quantities (a force and a stress) get one panel each, stacked vertically.

use super::history::History;
use crate::error::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Size of a single- or two-panel figure in pixels.
pub const WIDTH: u32 = 1200;
pub const HEIGHT: u32 = 700;
/// Height added per panel beyond two, so stacked panels stay readable.
const PANEL_HEIGHT: u32 = 300;
/// Pixel columns a series is decimated to: about the width of a plot area.
pub const DRAW_BUCKETS: usize = 1100;

/// The plotters family name the embedded font is registered under; plotters' own default
/// text (tick labels) asks for it too.
const FONT_FAMILY: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static FONT: Once = Once::new();

/// Tableau 10: distinct colours that stay distinct in print.
const PALETTE: [RGBColor; 10] = [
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

/// A labelled point drawn on top of the series (e.g. the P1 and P2 impact peaks).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// What a history column measures, read from its variable key (the name before `:`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Force,
    Moment,
    Stress,
    Displacement,
    Rotation,
    Velocity,
    AngularVelocity,
    Acceleration,
    AngularAcceleration,
    Energy,
    Strain,
    Other,
}

impl Quantity {
    /// `CFN:WHEEL-RAIL` is a force, `MISES:max(JOINTBAR)` a stress, `U2:N12` a
    /// displacement, `ALLKE` an energy.
    pub fn of_column(name: &str) -> Quantity {
        let key = name.split([':', '(']).next().unwrap_or(name);
        // `U2` -> (`U`, `2`): the component number does not change the quantity.
        let base = key.trim_end_matches(|c: char| c.is_ascii_digit());
        match base {
            "CFN" | "CFS" | "CFT" | "CF" | "RF" | "SF" => Quantity::Force,
            "RM" | "CM" | "SM" => Quantity::Moment,
            "MISES" | "MISESEND" | "S" | "TRESC" | "PRESS" | "CPRESS" => Quantity::Stress,
            "U" | "COPEN" => Quantity::Displacement,
            "UR" => Quantity::Rotation,
            "V" => Quantity::Velocity,
            "VR" => Quantity::AngularVelocity,
            "A" => Quantity::Acceleration,
            "AR" => Quantity::AngularAcceleration,
            "PEEQ" | "E" | "LE" | "PE" => Quantity::Strain,
            _ if base.starts_with("ALL") || base == "ETOTAL" => Quantity::Energy,
            _ => Quantity::Other,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Force => "Force",
            Quantity::Moment => "Moment",
            Quantity::Stress => "Stress",
            Quantity::Displacement => "Displacement",
            Quantity::Rotation => "Rotation",
            Quantity::Velocity => "Velocity",
            Quantity::AngularVelocity => "Angular velocity",
            Quantity::Acceleration => "Acceleration",
            Quantity::AngularAcceleration => "Angular acceleration",
            Quantity::Energy => "Energy",
            Quantity::Strain => "Strain",
            Quantity::Other => "Value",
        }
    }

    /// Display units, largest first, as (size in SI units, symbol).
    fn units(self) -> &'static [(f64, &'static str)] {
        match self {
            Quantity::Force => &[(1e6, "MN"), (1e3, "kN"), (1.0, "N")],
            Quantity::Moment => &[(1e6, "MN·m"), (1e3, "kN·m"), (1.0, "N·m")],
            Quantity::Stress => &[(1e6, "MPa"), (1e3, "kPa"), (1.0, "Pa")],
            Quantity::Displacement => &[(1.0, "m"), (1e-3, "mm"), (1e-6, "µm")],
            Quantity::Rotation => &[(1.0, "rad"), (1e-3, "mrad")],
            Quantity::Velocity => &[(1.0, "m/s"), (1e-3, "mm/s")],
            Quantity::AngularVelocity => &[(1.0, "rad/s")],
            Quantity::Acceleration => &[(1.0, "m/s²")],
            Quantity::AngularAcceleration => &[(1.0, "rad/s²")],
            Quantity::Energy => &[(1e6, "MJ"), (1e3, "kJ"), (1.0, "J")],
            Quantity::Strain => &[(1.0, "-")],
            Quantity::Other => &[(1.0, "")],
        }
    }

    /// The unit that shows values up to `max_abs` with 1 to 3 digits before the point
    /// (0.12e9 Pa -> MPa, 2.5e-3 m -> mm).
    pub fn display_unit(self, max_abs: f64) -> (f64, &'static str) {
        let units = self.units();
        let fits = units.iter().find(|(size, _)| max_abs >= *size);
        *fits.unwrap_or(&units[units.len() - 1])
    }

    /// The axis label for this quantity in the unit `symbol`: `Force (kN)`.
    fn axis_label(self, symbol: &str) -> String {
        if symbol.is_empty() {
            self.name().to_string()
        } else {
            format!("{} ({symbol})", self.name())
        }
    }
}

/// At most two points per bucket of equal x width: the smallest and the largest y, in their
/// original order. Drawn as a line this is pixel-identical to the full series when the
/// buckets are pixel columns, and every extreme (a one-sample impact spike) survives.
/// Non-finite points are dropped. A series that is short, or whose x is not
/// non-decreasing (an x-y curve rather than a signal), is returned as it is.
pub fn decimate_min_max(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let monotonic = finite.windows(2).all(|w| w[0].0 <= w[1].0);
    if buckets == 0 || finite.len() <= 2 * buckets || !monotonic {
        return finite;
    }
    let x0 = finite[0].0;
    let span = finite[finite.len() - 1].0 - x0;
    if span <= 0.0 {
        return finite;
    }
    let bucket_of = |x: f64| (((x - x0) / span * buckets as f64) as usize).min(buckets - 1);
    let mut out = Vec::with_capacity(2 * buckets);
    let mut start = 0;
    while start < finite.len() {
        let bucket = bucket_of(finite[start].0);
        let (mut lo, mut hi) = (start, start);
        let mut end = start + 1;
        while end < finite.len() && bucket_of(finite[end].0) == bucket {
            if finite[end].1 < finite[lo].1 {
                lo = end;
            }
            if finite[end].1 > finite[hi].1 {
                hi = end;
            }
            end += 1;
        }
        out.push(finite[lo.min(hi)]);
        if lo != hi {
            out.push(finite[lo.max(hi)]);
        }
        start = end;
    }
    out
}

/// A horizontal or vertical reference line across a panel (a static load, an arrival).
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    pub label: String,
    /// y of a horizontal line, x of a vertical one, in the panel's display units.
    pub at: f64,
}

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Legend {
    #[default]
    UpperRight,
    LowerRight,
    UpperLeft,
    LowerLeft,
}

/// One chart of a figure: its caption and axes, its series (already in display units) and
/// what is drawn over them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// A line above the chart saying what it shows (empty: none).
    pub caption: String,
    pub x_label: String,
    pub y_label: String,
    /// (legend name, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    pub markers: Vec<Marker>,
    pub hlines: Vec<RefLine>,
    pub vlines: Vec<RefLine>,
    /// The x range drawn (`None`: that of the series and markers).
    pub x_range: Option<(f64, f64)>,
    /// Where the legend goes (below: the y range is extended downwards to make room).
    pub legend: Legend,
}

/// A figure: a title over panels stacked vertically.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
}

impl Panel {
    /// A panel of history columns of one quantity against time in s, in `unit` if given,
    /// else in the unit that suits their largest value.
    pub fn of_columns(
        history: &History,
        columns: &[usize],
        y_label: Option<&str>,
        unit: Option<(f64, &str)>,
    ) -> Panel {
        Panel::of_columns_against(history, columns, y_label, unit, "Time (s)", &|t| t)
    }

    /// [`Panel::of_columns`] against `x(t)` labelled `x_label`.
    pub fn of_columns_against(
        history: &History,
        columns: &[usize],
        y_label: Option<&str>,
        unit: Option<(f64, &str)>,
        x_label: &str,
        x: &dyn Fn(f64) -> f64,
    ) -> Panel {
        let quantity = Quantity::of_column(&history.columns[columns[0]]);
        let max_abs = columns
            .iter()
            .flat_map(|&c| history.values[c].iter())
            .filter(|v| v.is_finite())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let (size, symbol) = unit.unwrap_or_else(|| quantity.display_unit(max_abs));
        let series = columns
            .iter()
            .map(|&c| {
                let points = history.points(c).into_iter().map(|(t, v)| (x(t), v / size));
                let points: Vec<(f64, f64)> = points.collect();
                (
                    history.columns[c].clone(),
                    decimate_min_max(&points, DRAW_BUCKETS),
                )
            })
            .collect();
        let y_label = match y_label {
            Some(label) => format!("{label} ({symbol})"),
            None => quantity.axis_label(symbol),
        };
        Panel {
            x_label: x_label.to_string(),
            y_label,
            series,
            ..Panel::default()
        }
    }
}

/// Plot `columns` of the history CSV against time into `png` (see the module comment for
/// how names select columns and how panels are formed). Returns the path written.
pub fn plot_columns(
    history_csv: &Path,
    columns: &[String],
    png: &Path,
    title: &str,
) -> Result<PathBuf, Error> {
    let history = History::read(history_csv)?;
    let selected = history.select(columns)?;
    let figure = Figure {
        title: title.to_string(),
        panels: quantity_panels(&history, &selected),
    };
    draw(png, &figure)
}

/// The selected columns grouped into one panel per quantity, in order of first appearance.
pub fn quantity_panels(history: &History, selected: &[usize]) -> Vec<Panel> {
    let mut groups: Vec<(Quantity, Vec<usize>)> = Vec::new();
    for &c in selected {
        let q = Quantity::of_column(&history.columns[c]);
        match groups.iter_mut().find(|(g, _)| *g == q) {
            Some((_, members)) => members.push(c),
            None => groups.push((q, vec![c])),
        }
    }
    groups
        .iter()
        .map(|(_, members)| Panel::of_columns(history, members, None, None))
        .collect()
}

/// A generic x-y figure: every series on one chart, in the units the caller states in the
/// labels. Long monotonic series are decimated like histories.
pub fn plot_series(
    png: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<PathBuf, Error> {
    plot_series_with_markers(png, title, x_label, y_label, series, &[])
}

/// [`plot_series`] with labelled points drawn on top (e.g. P1 and P2 on a wheel force).
pub fn plot_series_with_markers(
    png: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    markers: &[Marker],
) -> Result<PathBuf, Error> {
    let panel = Panel {
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        series: series
            .iter()
            .map(|(name, points)| (name.clone(), decimate_min_max(points, DRAW_BUCKETS)))
            .collect(),
        markers: markers.to_vec(),
        ..Panel::default()
    };
    let figure = Figure {
        title: title.to_string(),
        panels: vec![panel],
    };
    draw(png, &figure)
}

/// The figures every run writes next to its CSVs (see `post::figures`), with the impact
/// peaks summary.json holds, if any. Returns the paths written.
pub fn run_figures(run_dir: &Path) -> Result<Vec<PathBuf>, Error> {
    super::figures::run_figures(run_dir)
}

fn register_font() {
    FONT.call_once(|| {
        // The bytes are a known-good TTF compiled in, so this cannot fail at run time; the
        // unit test `embedded_font_registers` checks it.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

/// Figure height for `panels` stacked charts.
pub fn figure_height(panels: usize) -> u32 {
    HEIGHT.max(100 + PANEL_HEIGHT * panels as u32)
}

/// Draw `figure` into the PNG `png` ([`WIDTH`] x [`figure_height`]). Returns the path.
pub fn draw(png: &Path, figure: &Figure) -> Result<PathBuf, Error> {
    register_font();
    let size = (WIDTH, figure_height(figure.panels.len()));
    let draw_error = |e: &dyn std::fmt::Display| {
        Error::io(
            format!("drawing {}", png.display()),
            std::io::Error::other(e.to_string()),
        )
    };
    let root = BitMapBackend::new(png, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_error(&e))?;
    let body = root
        .titled(&figure.title, (FONT_FAMILY, 28))
        .map_err(|e| draw_error(&e))?;
    let areas = body.split_evenly((figure.panels.len().max(1), 1));
    for (panel, area) in figure.panels.iter().zip(&areas) {
        draw_panel(area, panel).map_err(|e| draw_error(&e))?;
    }
    root.present().map_err(|e| draw_error(&e))?;
    Ok(png.to_path_buf())
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    panel: &Panel,
) -> Result<(), Box<dyn std::error::Error>> {
    let points = || panel.series.iter().flat_map(|(_, p)| p.iter());
    let in_range = |x: f64| panel.x_range.is_none_or(|(a, b)| x >= a && x <= b);
    let marker_points = panel.markers.iter().map(|m| (m.x, m.y));
    let (x0, x1) = match panel.x_range {
        Some(range) => range,
        None => padded_range(
            points()
                .map(|p| p.0)
                .chain(marker_points.clone().map(|p| p.0)),
            0.0,
        ),
    };
    let ys = points()
        .filter(|p| in_range(p.0))
        .map(|p| p.1)
        .chain(marker_points.filter(|p| in_range(p.0)).map(|p| p.1))
        .chain(panel.hlines.iter().map(|l| l.at));
    // Headroom above for the marker labels.
    let (y0, y1) = padded_range(ys, 0.05);
    let span = y1 - y0;
    let y1 = if panel.markers.is_empty() {
        y1
    } else {
        y1 + 0.2 * span
    };
    // Room below for a legend placed there, so that it covers no data.
    let y0 = match panel.legend {
        Legend::LowerRight | Legend::LowerLeft if !panel.series.is_empty() => y0 - 0.25 * span,
        _ => y0,
    };
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        // Room for the last x tick label.
        .margin_right(40)
        .x_label_area_size(50)
        .y_label_area_size(90);
    if !panel.caption.is_empty() {
        builder.caption(panel.caption.as_str(), (FONT_FAMILY, 20));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FONT_FAMILY, 20))
        .label_style((FONT_FAMILY, 15))
        // A few light lines between labelled ones: a grid to read values, not a texture.
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;
    for (i, (name, series)) in panel.series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        // Dense (decimated) signals read best in 1 px, sparse curves in 2 px.
        let width = if series.len() > DRAW_BUCKETS { 1 } else { 2 };
        let style = colour.stroke_width(width);
        let inside = series.iter().copied().filter(|p| in_range(p.0));
        chart
            .draw_series(LineSeries::new(inside, style))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
    }
    let grey = RGBColor(90, 90, 90);
    let text_style = || TextStyle::from((FONT_FAMILY, 16).into_font()).color(&BLACK);
    for line in &panel.hlines {
        let dashes =
            DashedLineSeries::new([(x0, line.at), (x1, line.at)], 8, 5, grey.stroke_width(2));
        chart.draw_series(dashes)?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((x0, line.at))
                + plotters::element::Text::new(line.label.clone(), (8, -20), text_style()),
        ))?;
    }
    for line in &panel.vlines {
        let dashes =
            DashedLineSeries::new([(line.at, y0), (line.at, y1)], 8, 5, grey.stroke_width(2));
        chart.draw_series(dashes)?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((line.at, y0))
                + plotters::element::Text::new(line.label.clone(), (6, -22), text_style()),
        ))?;
    }
    // Labels stagger upwards so that peaks close in time stay readable.
    for (i, marker) in panel.markers.iter().filter(|m| in_range(m.x)).enumerate() {
        let at = (marker.x, marker.y);
        chart.draw_series(std::iter::once(Circle::new(at, 6, BLACK.filled())))?;
        let text = format!("{} = {:.1}", marker.label, marker.y);
        let lift = -22 - 18 * (i as i32 % 3);
        chart.draw_series(std::iter::once(
            EmptyElement::at(at) + plotters::element::Text::new(text, (10, lift), text_style()),
        ))?;
    }
    if !panel.series.is_empty() {
        chart
            .configure_series_labels()
            .position(match panel.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            })
            .label_font((FONT_FAMILY, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// The range of `values` widened by `pad` of its span on each side; a flat or empty set gets
/// a range around it so the axes can still be drawn.
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span > 1e-12 * hi.abs().max(lo.abs()) {
        (lo - pad * span, hi + pad * span)
    } else {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_font_registers() {
        let result = plotters::style::register_font("railfe-test", FontStyle::Normal, FONT_BYTES);
        assert!(result.is_ok(), "DejaVuSans.ttf must parse as a font");
    }

    /// A 100 000-sample signal of amplitude 1 with one sample at +10 and one at -7: the
    /// decimated series must keep both exactly, at their times, in at most 2 points per bucket.
    #[test]
    fn decimation_keeps_single_sample_spikes() {
        let n = 100_000;
        let mut points: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = i as f64 * 1e-5;
                (t, (2.0 * std::f64::consts::PI * 50.0 * t).sin())
            })
            .collect();
        points[54_321].1 = 10.0;
        points[77_777].1 = -7.0;
        let decimated = decimate_min_max(&points, 1000);
        assert!(decimated.len() <= 2000, "{} points", decimated.len());
        let max = decimated
            .iter()
            .copied()
            .fold((0.0, f64::MIN), |m, p| if p.1 > m.1 { p } else { m });
        let min = decimated
            .iter()
            .copied()
            .fold((0.0, f64::MAX), |m, p| if p.1 < m.1 { p } else { m });
        assert_eq!(max, points[54_321]);
        assert_eq!(min, points[77_777]);
        // Order is preserved, so the line is drawn left to right.
        assert!(decimated.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn decimation_leaves_short_and_non_monotonic_series_and_drops_non_finite() {
        let short = [(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)];
        assert_eq!(decimate_min_max(&short, 10), vec![(0.0, 1.0), (2.0, 3.0)]);
        // A closed curve (x goes back): drawing order matters more than size.
        let circle: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 * 0.0628).cos())
            .zip((0..100).map(|i| (i as f64 * 0.0628).sin()))
            .collect();
        assert_eq!(decimate_min_max(&circle, 10), circle);
    }

    #[test]
    fn quantity_and_unit_from_the_column_name() {
        assert_eq!(Quantity::of_column("CFN:WHEEL-RAIL"), Quantity::Force);
        assert_eq!(Quantity::of_column("RF2:N7"), Quantity::Force);
        assert_eq!(Quantity::of_column("MISES:max(JOINTBAR)"), Quantity::Stress);
        assert_eq!(Quantity::of_column("S11:E5"), Quantity::Stress);
        assert_eq!(Quantity::of_column("U2:N12"), Quantity::Displacement);
        assert_eq!(Quantity::of_column("UR3:N12"), Quantity::Rotation);
        assert_eq!(Quantity::of_column("V2:WHEEL"), Quantity::Velocity);
        assert_eq!(Quantity::of_column("A2:N12"), Quantity::Acceleration);
        assert_eq!(Quantity::of_column("ALLKE"), Quantity::Energy);
        assert_eq!(Quantity::of_column("ETOTAL"), Quantity::Energy);
        assert_eq!(Quantity::of_column("PEEQ:max(RAIL)"), Quantity::Strain);
        assert_eq!(Quantity::of_column("FOO"), Quantity::Other);
        // The thesis' joint-bar peak 0.12 GPa reads as 120 MPa, 125 kN as kN, 1.5 mm as mm.
        assert_eq!(Quantity::Stress.display_unit(0.12e9), (1e6, "MPa"));
        assert_eq!(Quantity::Force.display_unit(125e3), (1e3, "kN"));
        assert_eq!(Quantity::Displacement.display_unit(1.5e-3), (1e-3, "mm"));
        assert_eq!(Quantity::Displacement.display_unit(0.0), (1e-6, "µm"));
        assert_eq!(Quantity::Stress.axis_label("MPa"), "Stress (MPa)");
    }

    fn history() -> History {
        History {
            path: PathBuf::from("run/history.csv"),
            columns: ["CFN:WHEEL-RAIL", "U2:N12", "U2:N13", "U1:N12"]
                .map(String::from)
                .to_vec(),
            time: vec![0.0, 1.0],
            values: vec![vec![0.0, 1.0]; 4],
        }
    }

    #[test]
    fn select_by_exact_name_or_prefix_once_each() {
        let h = history();
        let specs = [
            "U2:".to_string(),
            "CFN:WHEEL-RAIL".to_string(),
            "U2:N12".to_string(),
        ];
        assert_eq!(h.select(&specs).unwrap(), vec![1, 2, 0]);
        assert_eq!(h.select(&["U".to_string()]).unwrap(), vec![1, 2, 3]);
        let err = h.select(&["MISES".to_string()]).unwrap_err().to_string();
        assert!(
            err.starts_with("run/history.csv:1: no column `MISES`"),
            "{err}"
        );
        assert!(
            err.contains("CFN:WHEEL-RAIL, U2:N12, U2:N13, U1:N12"),
            "{err}"
        );
    }

    #[test]
    fn columns_of_one_quantity_share_a_panel() {
        let h = history();
        let panels = quantity_panels(&h, &[1, 0, 3]);
        let labels: Vec<&str> = panels.iter().map(|p| p.y_label.as_str()).collect();
        // Largest |U| is 1 m, largest force 1 N.
        assert_eq!(labels, ["Displacement (m)", "Force (N)"]);
        assert_eq!(panels[0].series.len(), 2);
    }

    #[test]
    fn read_reports_file_and_line_of_a_bad_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.csv");
        std::fs::write(&path, "time,U2:N1\n0e0,1e-3\n1e-3,oops\n").unwrap();
        let err = History::read(&path).unwrap_err().to_string();
        assert!(
            err.ends_with(":3: expected a number in every field"),
            "{err}"
        );
        std::fs::write(&path, "time,U2:N1\n0e0,NaN\n1e-3,-inf\n").unwrap();
        let h = History::read(&path).unwrap();
        assert!(h.values[0][0].is_nan() && h.values[0][1] == f64::NEG_INFINITY);
    }

    #[test]
    fn padded_range_handles_flat_and_empty_sets() {
        assert_eq!(padded_range([1.0, 3.0].into_iter(), 0.5), (0.0, 4.0));
        assert_eq!(padded_range([2.0, 2.0].into_iter(), 0.05), (1.8, 2.2));
        assert_eq!(padded_range([0.0].into_iter(), 0.05), (-1.0, 1.0));
        assert_eq!(padded_range(std::iter::empty(), 0.05), (0.0, 1.0));
    }
}
