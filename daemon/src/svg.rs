//! The diagnostic pictures, drawn with `plotters` into SVG: [`draw`] for `estimate --svg` (one solve) and
//! [`history`](fn@history) for `azbias plot` (a daemon's report history).
//!
//! `estimate --svg` shows what an alignment engineer checks, from the window's own plots: the map (sites, each
//! radar's plots as measured and after correction, the solved tracks), then one row per radar with the azimuth
//! residual against azimuth (a constant offset is the azimuth bias, a once-per-revolution sine the eccentricity),
//! the range residual against range (a slope is the range gain, an offset the range bias), and the corrected
//! residuals against time in sigmas (drifts and jumps). Residuals are against the solved tracks, before and after
//! correcting the plots for the radar's estimated errors. Every series is thinned to at most a few hundred points
//! evenly spread over the data (`thin`): the file stays small, and the fit is untouched (it used every plot).
//! Axes span the central 99 % of the points, so a few reflections do not squash the picture.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::report::{RadarReport, Report, ReportedTerm, Status, REPORTED_TERMS};
use crate::station::StationConfig;
use crate::station::{Solution, SolvedPlot};

mod history;
pub use history::history;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Width of both pictures (px).
const WIDTH_PX: u32 = 1500;
/// Height of the title line, of the map and of one radar's row of `estimate --svg` (px).
const TITLE_PX: u32 = 40;
const MAP_PX: u32 = 640;
const ROW_PX: u32 = 270;
/// Height of one term's panel of `azbias plot` (px).
const TERM_PX: u32 = 300;
/// Points drawn in all of `estimate --svg` (about 90 bytes each), shared evenly by its series: each radar has two
/// on the map and two in each of its three panels.
const POINTS_DRAWN: usize = 2400;
const SERIES_PER_RADAR: usize = 8;
/// Fewest and most points drawn per series, whatever the number of radars.
const SERIES_POINTS: Range<usize> = 40..150;
/// Most reports drawn per radar and term of `azbias plot`.
const MAX_REPORTS: usize = 600;
const FONT: &str = "sans-serif";

/// One colour per radar (cycled past 10).
const COLOURS: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x7f, 0x7f, 0x7f),
];
/// Plots before correction.
const BEFORE: RGBColor = RGBColor(0x99, 0x99, 0x99);

fn colour(radar: usize) -> RGBColor {
    COLOURS[radar % COLOURS.len()]
}

fn failed<E: std::error::Error + Send + Sync>(error: DrawingAreaErrorKind<E>) -> String {
    format!("drawing the SVG: {error}")
}

/// At most `max` of `items`, evenly spread, the first and the last among them.
fn thin<T: Copy>(items: &[T], max: usize) -> Vec<T> {
    if items.len() <= max || max < 2 {
        return items.to_vec();
    }
    (0..max).map(|i| items[i * (items.len() - 1) / (max - 1)]).collect()
}

/// An axis range over the central 99 % of `values`, padded; `fallback` when there are none.
fn axis(values: impl Iterator<Item = f64>, fallback: Range<f64>) -> Range<f64> {
    let mut values: Vec<f64> = values.filter(|value| value.is_finite()).collect();
    if values.is_empty() {
        return fallback;
    }
    values.sort_by(f64::total_cmp);
    let last = values.len() - 1;
    let (low, high) = (values[last * 5 / 1000], values[last - last * 5 / 1000]);
    let pad = ((high - low) * 0.08).max(low.abs().max(high.abs()) * 1e-3).max(1e-12);
    (low - pad)..(high + pad)
}

/// One series of a scatter panel.
struct Scatter {
    label: String,
    style: ShapeStyle,
    points: Vec<(f64, f64)>,
}

/// A scatter panel: `series` over `x` (the y axis from the points), each thinned to `max_points` of the points
/// inside the axes.
fn scatter(
    area: &Area,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    x: Range<f64>,
    series: &[Scatter],
    max_points: usize,
) -> Result<(), String> {
    let y = axis(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)), -1.0..1.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 15))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(62)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(failed)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(8)
        .y_labels(6)
        .max_light_lines(0)
        .label_style((FONT, 11))
        .draw()
        .map_err(failed)?;
    for series in series {
        let inside: Vec<(f64, f64)> = series
            .points
            .iter()
            .copied()
            .filter(|(px, py)| x.contains(px) && y.contains(py))
            .collect();
        let style = series.style;
        chart
            .draw_series(
                thin(&inside, max_points)
                    .into_iter()
                    .map(|point| Circle::new(point, 2, style)),
            )
            .map_err(failed)?
            .label(series.label.as_str())
            .legend(move |(lx, ly)| Circle::new((lx + 8, ly), 3, style));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// An SVG picture `height` pixels high: `title` along the top, the rest drawn by `body`.
fn picture(height: u32, title: &str, body: impl FnOnce(&Area) -> Result<(), String>) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH_PX, height)).into_drawing_area();
        root.fill(&WHITE).map_err(failed)?;
        let (top, rest) = root.split_vertically(TITLE_PX);
        top.draw(&Text::new(title, (12, 12), (FONT, 17))).map_err(failed)?;
        body(&rest)?;
        root.present().map_err(failed)?;
    }
    Ok(svg)
}

/// A chart's legend of its labelled series, in the corner `position`.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, position: SeriesLabelPosition) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font((FONT, 11))
        .draw()
        .map_err(failed)
}

/// The `estimate --svg` picture of a solve.
pub fn draw(solution: &Solution, config: &StationConfig, report: &Report) -> Result<String, String> {
    let radars = config.radars.len().max(solution.sites.len());
    let height = TITLE_PX + MAP_PX + ROW_PX * radars as u32;
    let title = format!(
        "azbias estimate: {} aircraft, {} plots, window {:.0} to {:.0} s of day, solver {} ({}, {} iterations)",
        report.aircraft,
        report.plots,
        report.window.start_tod_s,
        report.window.end_tod_s,
        report.solver,
        report.termination,
        report.iterations
    );
    picture(height, &title, |rest| {
        let (map_row, rows) = rest.split_vertically(MAP_PX);
        let (map, legend) = map_row.split_horizontally(MAP_PX);
        let per_series =
            (POINTS_DRAWN / (radars.max(1) * SERIES_PER_RADAR)).clamp(SERIES_POINTS.start, SERIES_POINTS.end);
        draw_map(&map, solution, config, per_series)?;
        draw_terms(&legend, report)?;
        for (index, row) in rows.split_evenly((radars, 1)).iter().enumerate() {
            draw_radar_row(row, solution, config, index, per_series)?;
        }
        Ok(())
    })
}

/// The plots of radar `radar` in a solve, track after track.
fn plots_of(solution: &Solution, radar: usize) -> Vec<SolvedPlot> {
    solution
        .tracks
        .iter()
        .flat_map(|track| &track.plots)
        .filter(|plot| usize::from(plot.radar) == radar)
        .copied()
        .collect()
}

fn radar_name(config: &StationConfig, index: usize) -> String {
    config
        .radars
        .get(index)
        .map_or_else(|| format!("radar {index}"), |radar| radar.name.clone())
}

/// The map (km east and north of the system origin, one scale on both axes): plots as measured (rings) and after
/// correction (dots) per radar, the solved tracks, the sites.
fn draw_map(area: &Area, solution: &Solution, config: &StationConfig, per_series: usize) -> Result<(), String> {
    let km = |p: &[f64; 3]| (p[0] / 1000.0, p[1] / 1000.0);
    let points: Vec<(f64, f64)> = solution
        .sites
        .iter()
        .map(km)
        .chain(
            solution
                .tracks
                .iter()
                .flat_map(|t| t.plots.iter().map(|p| km(&p.measured))),
        )
        .collect();
    let (x, y) = (
        axis(points.iter().map(|p| p.0), -1.0..1.0),
        axis(points.iter().map(|p| p.1), -1.0..1.0),
    );
    // One scale on both axes: the longer span for both, centred.
    let half = (x.end - x.start).max(y.end - y.start) / 2.0;
    let (cx, cy) = ((x.start + x.end) / 2.0, (y.start + y.end) / 2.0);
    let mut chart = ChartBuilder::on(area)
        .caption("Map: plots as measured and after correction, solved tracks", (FONT, 15))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(50)
        .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))
        .map_err(failed)?;
    chart
        .configure_mesh()
        .x_desc("east (km)")
        .y_desc("north (km)")
        .max_light_lines(0)
        .label_style((FONT, 11))
        .draw()
        .map_err(failed)?;
    let radars = solution.sites.len();
    for radar in 0..radars {
        let plots = thin(&plots_of(solution, radar), per_series);
        let name = radar_name(config, radar);
        let ring = colour(radar).mix(0.6).stroke_width(1);
        chart
            .draw_series(plots.iter().map(|p| Circle::new(km(&p.measured), 3, ring)))
            .map_err(failed)?
            .label(format!("{name} as measured"))
            .legend(move |(lx, ly)| Circle::new((lx + 8, ly), 3, ring));
        let dot = colour(radar).filled();
        chart
            .draw_series(plots.iter().map(|p| Circle::new(km(&p.corrected), 1, dot)))
            .map_err(failed)?
            .label(format!("{name} corrected"))
            .legend(move |(lx, ly)| Circle::new((lx + 8, ly), 2, dot));
    }
    for (index, track) in solution.tracks.iter().enumerate() {
        let series = chart
            .draw_series(LineSeries::new(track.vertices.iter().map(km), BLACK.stroke_width(1)))
            .map_err(failed)?;
        if index == 0 {
            series
                .label("solved tracks")
                .legend(|(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 16, ly)], BLACK));
        }
    }
    for (index, site) in solution.sites.iter().enumerate() {
        let style = colour(index).filled();
        chart
            .draw_series(std::iter::once(TriangleMarker::new(km(site), 7, style)))
            .map_err(failed)?;
        chart
            .draw_series(std::iter::once(Text::new(
                radar_name(config, index),
                km(site),
                (FONT, 13),
            )))
            .map_err(failed)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)
}

/// Each radar's estimated terms as text beside the map.
fn draw_terms(area: &Area, report: &Report) -> Result<(), String> {
    const LINE_PX: i32 = 17;
    const COLUMN_PX: i32 = 420;
    area.draw(&Text::new(
        "Estimated errors (measured - true), 1 sigma",
        (20, 14),
        (FONT, 15),
    ))
    .map_err(failed)?;
    let bottom = area.dim_in_pixel().1 as i32 - LINE_PX;
    let (mut x, mut y) = (20, 14 + 2 * LINE_PX);
    for radar in &report.radars {
        let mut block = vec![format!(
            "{} (SAC/SIC {}/{}): {}, {} plots, {} outliers",
            radar.name,
            radar.sac,
            radar.sic,
            status_text(radar.status),
            radar.plots,
            radar.outliers
        )];
        for (term, value, sigma, unit) in terms_of(radar) {
            block.push(format!("    {term}: {value:+.5} ± {sigma:.5} {unit}"));
        }
        if let (Some(azimuth), Some(range)) = (radar.azimuth_residual_rms_deg, radar.range_residual_rms_m) {
            block.push(format!(
                "    RMS residual after correction: {azimuth:.4} deg, {range:.1} m"
            ));
        }
        // A radar's lines stay together: the next column when they do not fit below.
        if y + LINE_PX * block.len() as i32 > bottom && y > 14 + 2 * LINE_PX {
            (x, y) = (x + COLUMN_PX, 14 + 2 * LINE_PX);
        }
        for line in &block {
            area.draw(&Text::new(line.as_str(), (x, y), (FONT, 13)))
                .map_err(failed)?;
            y += LINE_PX;
        }
        y += LINE_PX;
    }
    Ok(())
}

fn status_text(status: Status) -> &'static str {
    match status {
        Status::Ok => "ok",
        Status::Unobservable => "unobservable",
        Status::Reference => "reference",
        Status::NoData => "no data",
    }
}

/// The estimated terms of a radar line: name, value, sigma, unit.
fn terms_of(radar: &RadarReport) -> Vec<(&'static str, f64, f64, &'static str)> {
    REPORTED_TERMS
        .iter()
        .filter_map(|term| Some((term.title, (term.value)(radar)?, (term.sigma)(radar)?, term.unit)))
        .collect()
}

/// One radar's row: azimuth residual against azimuth, range residual against range, corrected residuals in
/// sigmas against time.
fn draw_radar_row(
    area: &Area,
    solution: &Solution,
    config: &StationConfig,
    radar: usize,
    per_series: usize,
) -> Result<(), String> {
    let name = radar_name(config, radar);
    let plots = plots_of(solution, radar);
    let panels = area.split_evenly((1, 3));
    let before = BEFORE.stroke_width(1);
    let after = colour(radar).filled();
    let pairs =
        |x: fn(&SolvedPlot) -> f64, y: fn(&SolvedPlot) -> f64| plots.iter().map(|p| (x(p), y(p))).collect::<Vec<_>>();
    scatter(
        &panels[0],
        &format!("{name}: azimuth residual against azimuth"),
        ("azimuth (deg)", "residual (deg)"),
        0.0..360.0,
        &[
            Scatter {
                label: "before correction".to_owned(),
                style: before,
                points: pairs(
                    |p| p.azimuth_rad.to_degrees().rem_euclid(360.0),
                    |p| p.before.azimuth_rad.to_degrees(),
                ),
            },
            Scatter {
                label: "after correction".to_owned(),
                style: after,
                points: pairs(
                    |p| p.azimuth_rad.to_degrees().rem_euclid(360.0),
                    |p| p.after.azimuth_rad.to_degrees(),
                ),
            },
        ],
        per_series,
    )?;
    scatter(
        &panels[1],
        &format!("{name}: range residual against range"),
        ("range (km)", "residual (m)"),
        axis(plots.iter().map(|p| p.range_m / 1000.0), 0.0..1.0),
        &[
            Scatter {
                label: "before correction".to_owned(),
                style: before,
                points: pairs(|p| p.range_m / 1000.0, |p| p.before.range_m),
            },
            Scatter {
                label: "after correction".to_owned(),
                style: after,
                points: pairs(|p| p.range_m / 1000.0, |p| p.after.range_m),
            },
        ],
        per_series,
    )?;
    let (azimuth_sigma_rad, range_sigma_m) = config.radars.get(radar).map_or((1.0, 1.0), |radar| {
        (radar.azimuth_sigma_deg.to_radians(), radar.range_sigma_m)
    });
    let start_s = plots.iter().map(|p| p.time_s).fold(f64::INFINITY, f64::min);
    let minutes = |p: &SolvedPlot| (p.time_s - start_s) / 60.0;
    scatter(
        &panels[2],
        &format!("{name}: residuals after correction against time"),
        ("minutes into the window", "residual (sigmas)"),
        axis(plots.iter().map(minutes), 0.0..1.0),
        &[
            Scatter {
                label: "azimuth".to_owned(),
                style: after,
                points: plots
                    .iter()
                    .map(|p| (minutes(p), p.after.azimuth_rad / azimuth_sigma_rad))
                    .collect(),
            },
            Scatter {
                label: "range".to_owned(),
                style: BLACK.mix(0.5).stroke_width(1),
                points: plots
                    .iter()
                    .map(|p| (minutes(p), p.after.range_m / range_sigma_m))
                    .collect(),
            },
        ],
        per_series,
    )
}
