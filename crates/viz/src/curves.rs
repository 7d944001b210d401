//! Training-curve figures: for every metric (rewards as in Fig. 16, actor weight mean and
//! variance as in Fig. 15, capture rate in training and in the periodic evaluations) and every
//! x axis (rounds, env steps, wall-clock seconds), one PNG and one SVG. Capture figures can
//! carry labelled horizontal reference lines (a baseline's rate, a bound), so that the time
//! a learner takes to reach a level reads off the wall-clock figure. Runs of one algorithm are drawn as their mean with a min-max band (several seeds) or
//! as the smoothed curve over its raw values drawn faintly (one seed); algorithms share the
//! axes with a legend.

use crate::error::{draw, Result};
use crate::font::{ensure_registered, FAMILY};
use crate::series::{combine, run_points, Axis, Metric, RunLog};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Episodes in the moving average of the smoothed curves.
pub const SMOOTHING_WINDOW: usize = 50;
/// Grid points of combined (multi-seed) curves.
const GRID_POINTS: usize = 300;
/// Figure size in pixels.
pub const SIZE: (u32, u32) = (900, 540);

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// One drawn curve: a label and its points (x, y, band low, band high).
struct Curve {
    label: String,
    /// Its palette entry, fixed by the algorithm (`colour_of`), so that an algorithm keeps its
    /// colour in every figure whichever others have points there.
    colour: usize,
    line: Vec<(f64, f64)>,
    band: Option<Vec<(f64, f64, f64)>>,
    raw: Vec<(f64, f64)>,
}

/// The palette entry of an algorithm: the toolkit's learners in a fixed order, any other name
/// after them by its bytes.
fn colour_of(algorithm: &str) -> usize {
    const KNOWN: [&str; 4] = ["maddpg", "m3ddpg", "pso-m3ddpg", "mappo"];
    KNOWN.iter().position(|k| *k == algorithm).unwrap_or_else(|| {
        KNOWN.len() + algorithm.bytes().map(usize::from).sum::<usize>() % (PALETTE.len() - KNOWN.len())
    })
}

/// A labelled horizontal line on the capture figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Legend text, e.g. `interceptor`.
    pub label: String,
    /// Its capture rate.
    pub value: f64,
}

/// Draws every metric against every axis for `runs` into `out`, with `references` on the
/// capture figures; returns the files written. The evaluation figures are left out when no
/// run has periodic evaluations.
pub fn plot_runs(runs: &[RunLog], out: &Path, references: &[Reference]) -> Result<Vec<PathBuf>> {
    ensure_registered();
    std::fs::create_dir_all(out).map_err(|e| draw(out, e))?;
    let mut by_algorithm: BTreeMap<&str, Vec<&RunLog>> = BTreeMap::new();
    for run in runs {
        by_algorithm.entry(run.algorithm.as_str()).or_default().push(run);
    }
    let presets: Vec<&str> = {
        let mut p: Vec<&str> = runs.iter().map(|r| r.preset.as_str()).collect();
        p.sort();
        p.dedup();
        p
    };
    let seeds: Vec<u64> = runs.iter().filter_map(|r| r.seed).collect();
    let mut written = Vec::new();
    for metric in Metric::ALL {
        if metric == Metric::EvalCapture && runs.iter().all(|r| r.evals.is_empty()) {
            continue;
        }
        let references = if metric.is_capture() { references } else { &[] };
        for axis in [Axis::Rounds, Axis::EnvSteps, Axis::WallTime] {
            let curves: Vec<Curve> = by_algorithm
                .iter()
                .filter_map(|(algorithm, group)| {
                    let per_run: Vec<_> = group
                        .iter()
                        .map(|r| run_points(r, metric, axis, SMOOTHING_WINDOW))
                        .filter(|points| !points.is_empty())
                        .collect();
                    if per_run.is_empty() {
                        return None;
                    }
                    let colour = colour_of(algorithm);
                    Some(if per_run.len() == 1 {
                        Curve {
                            label: algorithm.to_string(),
                            colour,
                            line: per_run[0].iter().map(|p| (p.0, p.2)).collect(),
                            band: None,
                            raw: if metric.smoothed() {
                                per_run[0].iter().map(|p| (p.0, p.1)).collect()
                            } else {
                                Vec::new()
                            },
                        }
                    } else {
                        let combined = combine(&per_run, GRID_POINTS);
                        Curve {
                            label: format!("{algorithm} (mean of {} runs, band min-max)", per_run.len()),
                            colour,
                            line: combined.iter().map(|p| (p.0, p.1)).collect(),
                            band: Some(combined.iter().map(|p| (p.0, p.2, p.3)).collect()),
                            raw: Vec::new(),
                        }
                    })
                })
                .collect();
            let title = format!(
                "{} - {} vs {} ({})",
                presets.join(", "),
                metric.label(),
                axis.slug().replace('_', " "),
                seed_label(&seeds)
            );
            let stem = format!("{}_vs_{}", metric.slug(), axis.slug());
            let png = out.join(format!("{stem}.png"));
            let svg = out.join(format!("{stem}.svg"));
            draw_curves(
                BitMapBackend::new(&png, SIZE).into_drawing_area(),
                &curves,
                references,
                &title,
                metric,
                axis,
            )
            .map_err(|e| draw(&png, e))?;
            draw_curves(
                SVGBackend::new(&svg, SIZE).into_drawing_area(),
                &curves,
                references,
                &title,
                metric,
                axis,
            )
            .map_err(|e| draw(&svg, e))?;
            written.push(png);
            written.push(svg);
        }
    }
    Ok(written)
}

/// "seed 1", "seeds 1-3" (a run of consecutive seeds) or "seeds 1, 4, 9"; "no seed" when
/// none is known.
pub fn seed_label(seeds: &[u64]) -> String {
    let mut s = seeds.to_vec();
    s.sort_unstable();
    s.dedup();
    match s.as_slice() {
        [] => "no seed".to_string(),
        [one] => format!("seed {one}"),
        [first, .., last] if last - first + 1 == s.len() as u64 => format!("seeds {first}-{last}"),
        _ => format!(
            "seeds {}",
            s.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Tick labels of the rounds and env-steps axes: whole numbers ("500", not "500.0").
fn integer_label(x: &f64) -> String {
    format!("{:.0}", x)
}

/// A value axis tick: as few decimals as it needs (0.25, 40, -1.5), never "40.0".
pub(crate) fn tick_label(v: &f64) -> String {
    let text = format!("{:.3}", v);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// The value range of the curves, padded by 5 %.
fn extent(curves: &[Curve]) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    for c in curves {
        let band = c.band.iter().flatten().flat_map(|p| [(p.0, p.1), (p.0, p.2)]);
        for (x, y) in c.line.iter().chain(&c.raw).copied().chain(band) {
            xs = (xs.0.min(x), xs.1.max(x));
            ys = (ys.0.min(y), ys.1.max(y));
        }
    }
    if !xs.0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |(lo, hi): (f64, f64)| {
        let d = if hi > lo {
            (hi - lo) * 0.05
        } else {
            lo.abs().max(1.0) * 0.05
        };
        (lo - d, hi + d)
    };
    // The x axes count rounds, env steps or seconds, labelled as integers: a span of a few
    // units (one periodic evaluation) would repeat one label, so it spans at least 10, from 0
    // up when it starts there.
    let xs = if xs.1 - xs.0 < MIN_X_SPAN {
        let lo =
            ((xs.0 + xs.1) / 2.0 - MIN_X_SPAN / 2.0).max(if xs.0 >= 0.0 { 0.0 } else { f64::NEG_INFINITY });
        (lo, lo + MIN_X_SPAN)
    } else {
        xs
    };
    (xs, pad(ys))
}

/// The share of the y span kept free above and below when references are drawn.
const REFERENCE_PAD: f64 = 0.04;

/// Grey level, dash and gap (pixels) of the k-th reference line.
const REFERENCE_STYLES: [(u8, u32, u32); 4] = [(40, 10, 4), (90, 4, 4), (130, 14, 6), (70, 2, 3)];

/// The narrowest x axis drawn (see `extent`).
const MIN_X_SPAN: f64 = 10.0;

fn draw_curves<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[Curve],
    references: &[Reference],
    title: &str,
    metric: Metric,
    axis: Axis,
) -> std::result::Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let ((x0, x1), (mut y0, mut y1)) = extent(curves);
    if !references.is_empty() {
        for r in references {
            y0 = y0.min(r.value);
            y1 = y1.max(r.value);
        }
        // A reference at the data's edge would lie on the axis frame, where its dashes vanish
        // into the frame: keep every one inside the plotting area.
        let pad = REFERENCE_PAD * (y1 - y0).max(1e-3);
        (y0, y1) = (y0 - pad, y1 + pad);
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(axis.label())
        .x_label_formatter(&integer_label)
        .y_label_formatter(&tick_label)
        .y_desc(metric.label())
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .draw()
        .map_err(|e| err(&e))?;
    for curve in curves {
        let color = PALETTE[curve.colour % PALETTE.len()];
        if !curve.raw.is_empty() {
            chart
                .draw_series(LineSeries::new(curve.raw.iter().copied(), color.mix(0.18)))
                .map_err(|e| err(&e))?;
        }
        if let Some(band) = &curve.band {
            let mut outline: Vec<(f64, f64)> = band.iter().map(|p| (p.0, p.2)).collect();
            outline.extend(band.iter().rev().map(|p| (p.0, p.1)));
            chart
                .draw_series(std::iter::once(Polygon::new(outline, color.mix(0.2))))
                .map_err(|e| err(&e))?;
        }
        if let [only] = curve.line[..] {
            // One point (a single periodic evaluation) draws no line: mark it.
            chart
                .draw_series(std::iter::once(Circle::new(only, 4, color.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(LineSeries::new(curve.line.iter().copied(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(curve.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    for (k, r) in references.iter().enumerate() {
        // Grey shades apart from the learners' palette, each with its own dash pattern, so
        // that two references tell apart in print too.
        let (shade, dash, gap) = REFERENCE_STYLES[k % REFERENCE_STYLES.len()];
        let style = RGBColor(shade, shade, shade).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, r.value), (x1, r.value)],
                dash,
                gap,
                style,
            ))
            .map_err(|e| err(&e))?
            .label(format!("{} {}", r.label, tick_label(&r.value)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_evaluation_gets_an_x_axis_of_distinct_integer_ticks() {
        let curve = |line: Vec<(f64, f64)>| Curve {
            label: "a".into(),
            colour: 0,
            line,
            band: None,
            raw: Vec::new(),
        };
        let ((x0, x1), _) = extent(&[curve(vec![(250.0, 0.4), (251.0, 0.5)])]);
        assert!(
            (x1 - x0 - MIN_X_SPAN).abs() < 1e-9 && x0 <= 250.0 && x1 >= 251.0,
            "{x0} {x1}"
        );
        let ((x0, _), _) = extent(&[curve(vec![(1.0, 0.4)])]);
        assert_eq!(x0, 0.0, "an axis of rounds does not go below 0");
    }

    #[test]
    fn an_algorithm_keeps_its_colour_whatever_else_is_drawn() {
        let colours: Vec<usize> = ["maddpg", "m3ddpg", "pso-m3ddpg", "mappo"]
            .iter()
            .map(|a| colour_of(a))
            .collect();
        assert_eq!(colours, vec![0, 1, 2, 3]);
        assert!((4..PALETTE.len()).contains(&colour_of("two-sided")));
    }

    #[test]
    fn tick_labels_have_no_useless_decimals() {
        let labels: Vec<String> = [40.0, 0.25, -1.5, 0.1 + 0.2, -0.0001, 1e-9]
            .iter()
            .map(tick_label)
            .collect();
        assert_eq!(labels, ["40", "0.25", "-1.5", "0.3", "0", "0"]);
    }

    #[test]
    fn seed_labels_name_one_seed_a_range_or_a_list() {
        assert_eq!(seed_label(&[1]), "seed 1");
        assert_eq!(seed_label(&[3, 1, 2, 2]), "seeds 1-3");
        assert_eq!(seed_label(&[1, 4, 9]), "seeds 1, 4, 9");
        assert_eq!(seed_label(&[]), "no seed");
        assert_eq!(integer_label(&500.0), "500");
        assert_eq!(integer_label(&1234.4), "1234");
    }

    #[test]
    fn extents_cover_every_point_with_a_five_percent_margin() {
        let curve = Curve {
            label: "a".into(),
            colour: 0,
            line: vec![(0.0, 10.0), (100.0, 30.0)],
            band: Some(vec![(0.0, 5.0, 12.0), (100.0, 25.0, 50.0)]),
            raw: vec![(50.0, -10.0)],
        };
        let ((x0, x1), (y0, y1)) = extent(&[curve]);
        assert_eq!((x0, x1), (0.0, 100.0));
        assert!(
            (y0 - (-10.0 - 3.0)).abs() < 1e-9 && (y1 - (50.0 + 3.0)).abs() < 1e-9,
            "{y0} {y1}"
        );
    }
}
