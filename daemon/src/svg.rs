//! `estimate --svg`: the picture of a solve, as hand-written SVG text.
//!
//! A map of the system frame (east right, north up, equal scale) with the radar sites, each radar's plots of each
//! aircraft where the radar measured them (hollow rings) and where they lie after bias correction (dots), the
//! reconstructed tracks (dark polylines), a scale bar, and a legend with each radar's estimated bias.

use std::fmt::Write as _;

use crate::config::Config;
use crate::report::{Report, Status};
use crate::station::Solution;

const MAP_PX: f64 = 900.0;
const MARGIN_PX: f64 = 40.0;
const LEGEND_PX: f64 = 340.0;
/// One colour per radar (cycled past 16).
const COLOURS: [&str; 16] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f",
    "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd",
];

fn colour(radar: usize) -> &'static str {
    COLOURS[radar % COLOURS.len()]
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Maps system-frame metres to picture pixels.
struct Projection {
    min_x: f64,
    max_y: f64,
    scale: f64,
}

impl Projection {
    fn of(points: impl Iterator<Item = [f64; 2]>) -> Projection {
        let (mut min_x, mut max_x, mut min_y, mut max_y) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for [x, y] in points {
            min_x = min_x.min(x);
            max_x = max_x.max(x);
            min_y = min_y.min(y);
            max_y = max_y.max(y);
        }
        if min_x > max_x {
            (min_x, max_x, min_y, max_y) = (-1000.0, 1000.0, -1000.0, 1000.0);
        }
        let span = (max_x - min_x).max(max_y - min_y).max(1000.0) * 1.08;
        let centre = [(min_x + max_x) / 2.0, (min_y + max_y) / 2.0];
        Projection {
            min_x: centre[0] - span / 2.0,
            max_y: centre[1] + span / 2.0,
            scale: MAP_PX / span,
        }
    }

    fn px(&self, point: &[f64; 3]) -> (f64, f64) {
        (
            MARGIN_PX + (point[0] - self.min_x) * self.scale,
            MARGIN_PX + (self.max_y - point[1]) * self.scale,
        )
    }
}

/// The SVG document for a solve.
pub fn draw(solution: &Solution, config: &Config, report: &Report) -> String {
    let points = solution
        .sites
        .iter()
        .copied()
        .chain(
            solution
                .tracks
                .iter()
                .flat_map(|track| track.plots.iter().map(|plot| plot.measured)),
        )
        .map(|p| [p[0], p[1]]);
    let projection = Projection::of(points);
    let width = MAP_PX + 2.0 * MARGIN_PX + LEGEND_PX;
    let height = MAP_PX + 2.0 * MARGIN_PX;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r##"<rect x="{MARGIN_PX}" y="{MARGIN_PX}" width="{MAP_PX}" height="{MAP_PX}" fill="#fafafa" stroke="#ccc"/>"##
    );
    let _ = writeln!(
        svg,
        r#"<text x="{MARGIN_PX}" y="25" font-size="16">azbias estimate: {} aircraft, {} plots, window {:.0}–{:.0} s of day</text>"#,
        report.aircraft, report.plots, report.window.start_tod_s, report.window.end_tod_s
    );

    let _ = writeln!(
        svg,
        r#"<g id="measured" fill="none" stroke-width="0.8" opacity="0.55">"#
    );
    for track in &solution.tracks {
        for plot in &track.plots {
            let (x, y) = projection.px(&plot.measured);
            let _ = writeln!(
                svg,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="2.2" stroke="{}"/>"#,
                colour(usize::from(plot.radar))
            );
        }
    }
    let _ = writeln!(svg, "</g>");
    let _ = writeln!(svg, r#"<g id="corrected">"#);
    for track in &solution.tracks {
        for plot in &track.plots {
            let (x, y) = projection.px(&plot.corrected);
            let _ = writeln!(
                svg,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="1.2" fill="{}"/>"#,
                colour(usize::from(plot.radar))
            );
        }
    }
    let _ = writeln!(svg, "</g>");
    let _ = writeln!(svg, r##"<g id="tracks" fill="none" stroke="#222" stroke-width="1.2">"##);
    for track in &solution.tracks {
        let mut points = String::new();
        for vertex in &track.vertices {
            let (x, y) = projection.px(vertex);
            let _ = write!(points, "{x:.1},{y:.1} ");
        }
        let _ = writeln!(svg, r#"<polyline points="{}"/>"#, points.trim_end());
    }
    let _ = writeln!(svg, "</g>");
    let _ = writeln!(svg, r#"<g id="sites">"#);
    for (index, site) in solution.sites.iter().enumerate() {
        let (x, y) = projection.px(site);
        let name = config
            .radars
            .get(index)
            .map_or_else(|| format!("radar {index}"), |radar| radar.name.clone());
        let _ = writeln!(
            svg,
            r#"<path d="M {x:.1} {:.1} L {:.1} {:.1} L {:.1} {:.1} Z" fill="{}" stroke="black"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            y - 8.0,
            x - 7.0,
            y + 5.0,
            x + 7.0,
            y + 5.0,
            colour(index),
            x + 10.0,
            y + 4.0,
            escape(&name)
        );
    }
    let _ = writeln!(svg, "</g>");

    // Scale bar: a round number of km near a fifth of the map.
    let target_m = MAP_PX / projection.scale / 5.0;
    let magnitude = 10f64.powf(target_m.log10().floor());
    let bar_m = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|f| f * magnitude)
        .rfind(|m| *m <= target_m)
        .unwrap_or(magnitude);
    let bar_px = bar_m * projection.scale;
    let (bx, by) = (MARGIN_PX + 15.0, MARGIN_PX + MAP_PX - 15.0);
    let _ = writeln!(
        svg,
        r#"<g id="scale"><line x1="{bx}" y1="{by}" x2="{:.1}" y2="{by}" stroke="black" stroke-width="2"/><text x="{bx}" y="{:.1}">{} km</text><text x="{:.1}" y="{:.1}">N ↑</text></g>"#,
        bx + bar_px,
        by - 6.0,
        bar_m / 1000.0,
        MARGIN_PX + MAP_PX - 40.0,
        MARGIN_PX + 20.0
    );

    // Legend.
    let lx = MARGIN_PX * 2.0 + MAP_PX;
    let mut ly = MARGIN_PX + 10.0;
    let _ = writeln!(
        svg,
        r#"<g id="legend"><text x="{lx}" y="{ly}" font-weight="bold">Radars (azimuth bias)</text>"#
    );
    for (index, radar) in report.radars.iter().enumerate() {
        ly += 22.0;
        let bias = match (radar.status, radar.azimuth_bias_deg, radar.azimuth_bias_sigma_deg) {
            (Status::Ok, Some(bias), Some(sigma)) => format!("{bias:+.3}° ± {sigma:.3}°"),
            (Status::Unobservable, ..) => "unobservable".to_owned(),
            _ => "no data".to_owned(),
        };
        let _ = writeln!(
            svg,
            r#"<rect x="{lx}" y="{:.1}" width="12" height="12" fill="{}"/><text x="{:.1}" y="{ly:.1}">{} — {bias} ({} plots)</text>"#,
            ly - 11.0,
            colour(index),
            lx + 18.0,
            escape(&radar.name),
            radar.plots
        );
    }
    ly += 36.0;
    let _ = writeln!(svg, r#"<text x="{lx}" y="{ly}" font-weight="bold">Symbols</text>"#);
    let symbols = [
        (
            r##"<circle cx="{x}" cy="{y}" r="3" fill="none" stroke="#555"/>"##,
            "plot as measured",
        ),
        (
            r##"<circle cx="{x}" cy="{y}" r="2" fill="#555"/>"##,
            "plot after bias correction",
        ),
        (
            r##"<line x1="{x0}" y1="{y}" x2="{x1}" y2="{y}" stroke="#222" stroke-width="1.5"/>"##,
            "reconstructed track",
        ),
        (
            r##"<path d="M {x} {ya} L {x0} {yb} L {x1} {yb} Z" fill="#999" stroke="black"/>"##,
            "radar site",
        ),
    ];
    for (shape, label) in symbols {
        ly += 22.0;
        let (x, y) = (lx + 6.0, ly - 4.0);
        let shape = shape
            .replace("{x0}", &format!("{:.1}", x - 6.0))
            .replace("{x1}", &format!("{:.1}", x + 6.0))
            .replace("{ya}", &format!("{:.1}", y - 7.0))
            .replace("{yb}", &format!("{:.1}", y + 4.0))
            .replace("{x}", &format!("{x:.1}"))
            .replace("{y}", &format!("{y:.1}"));
        let _ = writeln!(svg, r#"{shape}<text x="{:.1}" y="{ly:.1}">{label}</text>"#, lx + 18.0);
    }
    ly += 36.0;
    let _ = writeln!(
        svg,
        r#"<text x="{lx}" y="{ly}">solver {}, {}, {:.1} ms</text></g>"#,
        escape(&report.solver),
        escape(&report.termination),
        report.solve_ms
    );
    let _ = writeln!(svg, "</svg>");
    svg
}
