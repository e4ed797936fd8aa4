//! Figures, as PNG and SVG, written with plotters: readable without the
//! Rerun viewer.
//!
//! - `per_goal.{png,svg}`: one panel per selector, one line per goal (mean
//!   over seeds, band ± one standard deviation), as in the paper's figures;
//! - `overall.{png,svg}`: overall performance of every selector on one plot;
//! - `wasted.{png,svg}`: fraction of wasted trials per window of trials.

use super::data::{RunData, SweepData};
use super::stats::band;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");
/// Trials per window of the wasted-trial figure.
pub const WASTED_WINDOW: usize = 200;

fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

/// One line with its band.
pub struct Series {
    pub name: String,
    pub color: RGBColor,
    /// (x, mean, low, high)
    pub points: Vec<(f64, f64, f64, f64)>,
}

type Res = Result<(), String>;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_max: f64,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Res {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..x_max.max(1.0), 0.0..1.02)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    for s in series {
        let mut poly: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.3)).collect();
        poly.extend(s.points.iter().rev().map(|p| (p.0, p.2)));
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly,
                s.color.mix(0.15).filled(),
            )))
            .map_err(e)?;
        let color = s.color;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|p| (p.0, p.1)),
                color.stroke_width(2),
            ))
            .map_err(e)?
            .label(s.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Draw `panels` side by side on any backend.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[(String, Vec<Series>)],
    x_max: f64,
    x_label: &str,
    y_label: &str,
) -> Res {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    for (area, (title, s)) in root
        .split_evenly((1, panels.len().max(1)))
        .iter()
        .zip(panels)
    {
        panel(area, title, x_max, x_label, y_label, s)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Draw `panels` side by side into `<dir>/<stem>.png` and `.svg`.
fn figure(
    dir: &Path,
    stem: &str,
    panels: &[(String, Vec<Series>)],
    x_max: f64,
    x_label: &str,
    y_label: &str,
) -> Res {
    register_font();
    let n = panels.len().max(1) as u32;
    let size = (460 * n, 380);
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw(
        BitMapBackend::new(&png, size).into_drawing_area(),
        panels,
        x_max,
        x_label,
        y_label,
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    draw(
        SVGBackend::new(&svg, size).into_drawing_area(),
        panels,
        x_max,
        x_label,
        y_label,
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(())
}

/// Mean and band over runs of `value(run, i)` at each evaluation `i`.
fn eval_curve(
    runs: &[RunData],
    value: impl Fn(&RunData, usize) -> f64,
) -> Vec<(f64, f64, f64, f64)> {
    let n = runs.iter().map(|r| r.evals.len()).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let v: Vec<f64> = runs.iter().map(|r| value(r, i)).collect();
            let (m, lo, hi) = band(&v, 0.0, 1.0);
            (runs[0].evals[i].trial as f64, m, lo, hi)
        })
        .collect()
}

/// Per-goal curves of one selector's runs.
pub fn goal_series(data: &SweepData, selector: &str) -> Vec<Series> {
    let runs = &data.runs[selector];
    data.goals
        .iter()
        .enumerate()
        .map(|(g, name)| Series {
            name: name.clone(),
            color: palette(g),
            points: eval_curve(runs, |r, i| r.evals[i].performance[g]),
        })
        .collect()
}

/// Overall performance per selector.
pub fn overall_series(data: &SweepData) -> Vec<Series> {
    data.runs
        .iter()
        .enumerate()
        .map(|(k, (sel, runs))| Series {
            name: sel.clone(),
            color: palette(k),
            points: eval_curve(runs, |r, i| r.evals[i].overall()),
        })
        .collect()
}

/// Wasted fraction per window of `WASTED_WINDOW` trials, per selector.
pub fn wasted_series(data: &SweepData) -> Vec<Series> {
    data.runs
        .iter()
        .enumerate()
        .map(|(k, (sel, runs))| {
            let n = runs.iter().map(|r| r.wasted.len()).min().unwrap_or(0);
            Series {
                name: sel.clone(),
                color: palette(k),
                points: (0..n / WASTED_WINDOW)
                    .map(|w| {
                        let v: Vec<f64> = runs
                            .iter()
                            .map(|r| {
                                let win = &r.wasted[w * WASTED_WINDOW..(w + 1) * WASTED_WINDOW];
                                win.iter().filter(|&&x| x).count() as f64 / WASTED_WINDOW as f64
                            })
                            .collect();
                        let (m, lo, hi) = band(&v, 0.0, 1.0);
                        (((w + 1) * WASTED_WINDOW) as f64, m, lo, hi)
                    })
                    .collect(),
            }
        })
        .collect()
}

/// Every figure of a sweep (or of one run) into `dir`.
pub fn write_all(data: &SweepData, dir: &Path) -> Res {
    let trials = data
        .runs
        .values()
        .flatten()
        .map(|r| r.summary.trials)
        .max()
        .unwrap_or(1) as f64;
    let seeds = |sel: &str| data.runs[sel].len();
    let per_goal: Vec<(String, Vec<Series>)> = data
        .runs
        .keys()
        .map(|sel| {
            (
                format!("{} · {} ({} seeds)", data.scenario, sel, seeds(sel)),
                goal_series(data, sel),
            )
        })
        .collect();
    figure(dir, "per_goal", &per_goal, trials, "trial", "performance")?;
    figure(
        dir,
        "overall",
        &[(
            format!("{}: overall performance", data.scenario),
            overall_series(data),
        )],
        trials,
        "trial",
        "performance",
    )?;
    figure(
        dir,
        "wasted",
        &[(
            format!("{}: wasted trials per {WASTED_WINDOW}", data.scenario),
            wasted_series(data),
        )],
        trials,
        "trial",
        "wasted fraction",
    )
}
