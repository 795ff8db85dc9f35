//! The `azbias plot` picture: a daemon's report history, every term of every radar over time with its 1-sigma
//! band.

use std::time::SystemTime;

use plotters::prelude::*;

use super::*;
use crate::report::Report;

/// The `azbias plot` picture: one panel per term that any report estimates, one line per radar with its 1-sigma
/// band, against hours since the first report. `times` are the reports' `time_utc`, parsed.
pub fn history(reports: &[Report], times: &[SystemTime]) -> Result<String, String> {
    let (Some(first), Some(first_time)) = (reports.first(), times.first()) else {
        return Err("no reports to draw".to_owned());
    };
    let hours: Vec<f64> = reports
        .iter()
        .zip(times)
        .map(|(report, time)| plot_time_s(first, *first_time, report, *time) / 3600.0)
        .collect();
    let names: Vec<&str> = reports
        .iter()
        .flat_map(|report| report.radars.iter().map(|radar| radar.name.as_str()))
        .fold(Vec::new(), |mut names, name| {
            if !names.contains(&name) {
                names.push(name);
            }
            names
        });
    let terms: Vec<&ReportedTerm> = REPORTED_TERMS
        .iter()
        .filter(|term| {
            reports
                .iter()
                .flat_map(|r| &r.radars)
                .any(|radar| (term.value)(radar).is_some())
        })
        .collect();
    if terms.is_empty() {
        return Err("no report estimates any term (every radar without data?)".to_owned());
    }
    let height = TITLE_PX + TERM_PX * terms.len() as u32;
    let span_h = hours.iter().copied().fold(1.0 / 60.0, f64::max);
    let last_time = times.last().copied().unwrap_or(*first_time);
    let start = first.window.end_tod_s.rem_euclid(86_400.0) as u64;
    let title = format!(
        "azbias reports: {} written from {} to {}; each term with its 1-sigma band against plot time",
        reports.len(),
        crate::report::format_utc(*first_time),
        crate::report::format_utc(last_time)
    );
    picture(height, &title, |rest| {
        for (term, area) in terms.iter().zip(rest.split_evenly((terms.len(), 1)).iter()) {
            // Per radar, the reports where this term has a value and a sigma: (hours, value, sigma).
            let series: Vec<Vec<Option<(f64, f64, f64)>>> = names
                .iter()
                .map(|name| {
                    let samples: Vec<Option<(f64, f64, f64)>> = reports
                        .iter()
                        .zip(&hours)
                        .map(|(report, hours)| {
                            let radar = report.radars.iter().find(|radar| radar.name == *name)?;
                            Some((*hours, (term.value)(radar)?, (term.sigma)(radar).unwrap_or(0.0)))
                        })
                        .collect();
                    thin(&samples, MAX_REPORTS)
                })
                .collect();
            let y = axis(
                series.iter().flatten().flatten().flat_map(|(_, v, s)| [v - s, v + s]),
                -1.0..1.0,
            );
            let caption = match term.unit {
                "" => term.title.to_owned(),
                unit => format!("{} ({unit})", term.title),
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&caption, (FONT, 15))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..span_h, y)
                .map_err(failed)?;
            let x_desc = format!(
                "hours of plot time since the first report's window end, {:02}:{:02}:{:02} UTC",
                start / 3600,
                start / 60 % 60,
                start % 60
            );
            chart
                .configure_mesh()
                .x_desc(x_desc.as_str())
                .y_desc(caption.as_str())
                .max_light_lines(0)
                .label_style((FONT, 11))
                .draw()
                .map_err(failed)?;
            for (radar, samples) in series.iter().enumerate() {
                draw_history_series(&mut chart, samples, colour(radar), names[radar])?;
            }
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    })
}

/// When `report`'s window ended, in seconds of plot time after `first`'s: its time of day, on the day its
/// wall-clock `time` says (relative to `first_time`), so that midnight and days without reports count.
fn plot_time_s(first: &Report, first_time: SystemTime, report: &Report, time: SystemTime) -> f64 {
    const DAY_S: f64 = 86_400.0;
    let wall_s = match time.duration_since(first_time) {
        Ok(after) => after.as_secs_f64(),
        Err(before) => -before.duration().as_secs_f64(),
    };
    let (first_end, end) = (first.window.end_tod_s, report.window.end_tod_s);
    let days = ((wall_s + first_end - end) / DAY_S).round();
    end + days * DAY_S - first_end
}

/// One radar's line and band in a term's panel, broken where the term had no value.
fn draw_history_series(
    chart: &mut Chart<'_, '_>,
    samples: &[Option<(f64, f64, f64)>],
    colour: RGBColor,
    name: &str,
) -> Result<(), String> {
    let mut labelled = false;
    for run in samples.split(Option::is_none).filter(|run| !run.is_empty()) {
        let run: Vec<(f64, f64, f64)> = run.iter().flatten().copied().collect();
        let band: Vec<(f64, f64)> = run
            .iter()
            .map(|(t, v, s)| (*t, v + s))
            .chain(run.iter().rev().map(|(t, v, s)| (*t, v - s)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, colour.mix(0.18).filled())))
            .map_err(failed)?;
        // A lone report has no line to draw: a dot says where it is.
        let line = chart
            .draw_series(
                LineSeries::new(run.iter().map(|(t, v, _)| (*t, *v)), colour.stroke_width(2))
                    .point_size(if run.len() == 1 { 3 } else { 0 }),
            )
            .map_err(failed)?;
        if !labelled {
            line.label(name)
                .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 16, ly)], colour.stroke_width(2)));
            labelled = true;
        }
    }
    Ok(())
}
