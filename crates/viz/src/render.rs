//! Trajectory pictures as in Figs. 17-22, from the rollout JSON Lines format: the field, every
//! UAV's path (pursuers in blues, evaders in reds), start markers, capture points,
//! out-of-bounds exits, and which pursuer hunts which evader. PNG and SVG.

use crate::error::{draw, input, Result};
use crate::font::{ensure_registered, FAMILY};
use plotters::coord::Shift;
use plotters::prelude::*;
use pursuit_runs::logging::read_jsonl_numbered;
use pursuit_runs::RunError;
use pursuit_sim::trajectory::Record;
use pursuit_sim::Outcome;
use std::path::{Path, PathBuf};

/// One episode read back from a trajectory file.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeTrace {
    /// Episode index.
    pub episode: u64,
    /// Field width and height.
    pub field: (f64, f64),
    /// Capture radius.
    pub capture_radius: f64,
    /// Pursuer ids and their evaders' ids.
    pub targets: Vec<(String, String)>,
    /// Evader ids and strategies.
    pub strategies: Vec<(String, String)>,
    /// Per agent (pursuers then evaders, header order): id and its positions, one per step
    /// record (t = 0, 1, ...).
    pub paths: Vec<(String, Vec<(f64, f64)>)>,
    /// (evader id, where it was caught).
    pub captures: Vec<(String, (f64, f64))>,
    /// (agent id, where it left the field).
    pub exits: Vec<(String, (f64, f64))>,
    /// How it ended; `None` for an episode the file has no end line for (a writer killed
    /// mid-episode).
    pub outcome: Option<Outcome>,
}

/// Reads every episode of a trajectory file, through the format's own types
/// (`pursuit_sim::trajectory::Record`). A malformed line is an error naming the file and the
/// line; a torn last line (no newline, not parseable: a writer killed mid-line) and a file
/// cut short after it still show what they have.
pub fn read_trajectories(path: &Path) -> Result<Vec<EpisodeTrace>> {
    let records = read_jsonl_numbered::<Record>(path).map_err(|e| match e {
        // The reader's message already names the line; the path is named once, here.
        RunError::Io { source, .. } => input(path, source),
        other => input(path, other),
    })?;
    let mut episodes = Vec::new();
    let mut current: Option<EpisodeTrace> = None;
    for (line, record) in records {
        match record {
            Record::Header(h) => {
                let mut paths: Vec<(String, Vec<(f64, f64)>)> =
                    h.pursuers.iter().map(|p| (p.id.clone(), Vec::new())).collect();
                paths.extend(h.evaders.iter().map(|e| (e.id.clone(), Vec::new())));
                current = Some(EpisodeTrace {
                    episode: h.episode,
                    field: (h.width, h.height),
                    capture_radius: h.capture_radius,
                    targets: h
                        .pursuers
                        .iter()
                        .map(|p| (p.id.clone(), p.target.clone()))
                        .collect(),
                    strategies: h
                        .evaders
                        .iter()
                        .map(|e| (e.id.clone(), e.strategy.clone()))
                        .collect(),
                    paths,
                    captures: Vec::new(),
                    exits: Vec::new(),
                    outcome: None,
                });
            }
            Record::Step(step) => {
                let ep = current
                    .as_mut()
                    .ok_or_else(|| input(path, format!("line {line}: step before any header")))?;
                let at: std::collections::HashMap<&str, (f64, f64)> =
                    step.agents.iter().map(|a| (a.id.as_str(), (a.x, a.y))).collect();
                for (id, points) in ep.paths.iter_mut() {
                    let xy = at
                        .get(id.as_str())
                        .ok_or_else(|| input(path, format!("line {line}: agent {id} missing")))?;
                    points.push(*xy);
                }
                let events = [
                    (&mut ep.captures, &step.captured),
                    (&mut ep.exits, &step.out_of_bounds),
                ];
                for (list, ids) in events {
                    for id in ids.iter().flatten() {
                        if let Some(xy) = at.get(id.as_str()) {
                            list.push((id.clone(), *xy));
                        }
                    }
                }
            }
            Record::End(end) => {
                let mut ep = current
                    .take()
                    .ok_or_else(|| input(path, format!("line {line}: end before any header")))?;
                ep.outcome = Some(end.outcome);
                episodes.push(ep);
            }
        }
    }
    if let Some(ep) = current {
        // A file cut short still shows what it has.
        episodes.push(ep);
    }
    Ok(episodes)
}

const PURSUER_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(23, 190, 207),
    RGBColor(65, 68, 181),
    RGBColor(100, 160, 230),
];
const EVADER_COLORS: [RGBColor; 4] = [
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(188, 40, 120),
    RGBColor(230, 110, 90),
];

fn color_of(id: &str, index: usize) -> RGBColor {
    if id.starts_with('p') {
        PURSUER_COLORS[index % PURSUER_COLORS.len()]
    } else {
        EVADER_COLORS[index % EVADER_COLORS.len()]
    }
}

/// Draws `episode` into `out/episode-E.png` and `.svg`; returns both paths.
pub fn render_episode(episode: &EpisodeTrace, out: &Path) -> Result<Vec<PathBuf>> {
    ensure_registered();
    std::fs::create_dir_all(out).map_err(|e| draw(out, e))?;
    let stem = format!("episode-{}", episode.episode);
    let png = out.join(format!("{stem}.png"));
    let svg = out.join(format!("{stem}.svg"));
    draw_episode(
        BitMapBackend::new(&png, (WIDTH, HEIGHT)).into_drawing_area(),
        episode,
    )
    .map_err(|e| draw(&png, e))?;
    draw_episode(
        SVGBackend::new(&svg, (WIDTH, HEIGHT)).into_drawing_area(),
        episode,
    )
    .map_err(|e| draw(&svg, e))?;
    Ok(vec![png, svg])
}

/// More UAVs than this make a crowd: no per-agent legend or hunt list, and marks and trails
/// sized to the field (a swarm of hundreds stays legible).
pub const CROWD: usize = 12;

/// Pixel sizes of one figure's marks: start dot, trail width, capture cross, capture ring,
/// exit triangle.
struct Marks {
    start: i32,
    trail: u32,
    cross: i32,
    ring: i32,
    exit: i32,
}

impl Marks {
    /// The paper-sized figure's marks, or for a crowd marks that shrink with the field: the
    /// capture radius in pixels of a 640-pixel plot, between 1 and the paper sizes.
    fn of(ep: &EpisodeTrace) -> Marks {
        if ep.paths.len() <= CROWD {
            return Marks {
                start: 5,
                trail: 2,
                cross: 8,
                ring: 14,
                exit: 9,
            };
        }
        let px = (ep.capture_radius / ep.field.0.max(ep.field.1) * 640.0).clamp(1.0, 5.0);
        Marks {
            start: px.round().max(1.0) as i32,
            trail: 1,
            cross: (px * 1.6).round() as i32,
            ring: (px * 2.8).round() as i32,
            exit: (px * 1.8).round() as i32,
        }
    }
}

/// The picture's size: the field's square panel, then the legend's column beside it (so that
/// the legend never covers the field's corner or the start markers there).
const FIELD_WIDTH: u32 = 720;
const LEGEND_WIDTH: u32 = 190;
const WIDTH: u32 = FIELD_WIDTH + LEGEND_WIDTH;
const HEIGHT: u32 = 760;

fn draw_episode<DB: DrawingBackend>(
    canvas: DrawingArea<DB, Shift>,
    ep: &EpisodeTrace,
) -> std::result::Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    canvas.fill(&WHITE).map_err(|e| err(&e))?;
    let (root, legend) = canvas.split_horizontally(FIELD_WIDTH);
    let mut entries: Vec<(String, ShapeStyle)> = Vec::new();
    let (w, h) = ep.field;
    let crowd = ep.paths.len() > CROWD;
    let marks = Marks::of(ep);
    let outcome = ep.outcome.map_or("unfinished", Outcome::name);
    let title = if crowd {
        let evaders = ep.paths.len() - ep.targets.len();
        format!(
            "episode {} ({outcome}): {} pursuers (blues), {evaders} evaders (reds), {} caught (x), {} out (triangles)",
            ep.episode,
            ep.targets.len(),
            ep.captures.len(),
            ep.exits.len()
        )
    } else {
        let hunts: Vec<String> = ep.targets.iter().map(|(p, e)| format!("{p}->{e}")).collect();
        format!("episode {} ({outcome}): {}", ep.episode, hunts.join(", "))
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.05 * w..1.05 * w, -0.05 * h..1.05 * h)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&crate::curves::tick_label)
        .y_label_formatter(&crate::curves::tick_label)
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (w, h)],
            BLACK.stroke_width(2),
        )))
        .map_err(|e| err(&e))?;
    let (mut p_index, mut e_index) = (0, 0);
    for (id, points) in &ep.paths {
        let index = if id.starts_with('p') {
            p_index += 1;
            p_index - 1
        } else {
            e_index += 1;
            e_index - 1
        };
        let color = color_of(id, index);
        let label = match ep.targets.iter().find(|(p, _)| p == id) {
            Some((_, target)) => format!("{id} (hunts {target})"),
            None => {
                let strategy = ep
                    .strategies
                    .iter()
                    .find(|(e, _)| e == id)
                    .map_or("?", |(_, s)| s.as_str());
                format!("{id} ({strategy})")
            }
        };
        let style = color.stroke_width(marks.trail);
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(|e| err(&e))?;
        if !crowd {
            entries.push((label, style));
        }
        if let Some(&start) = points.first() {
            chart
                .draw_series(std::iter::once(Circle::new(start, marks.start, color.filled())))
                .map_err(|e| err(&e))?;
        }
    }
    let cross_width = if crowd { 1 } else { 3 };
    for (_, at) in &ep.captures {
        chart
            .draw_series(std::iter::once(Cross::new(
                *at,
                marks.cross,
                BLACK.stroke_width(cross_width),
            )))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Circle::new(
                *at,
                marks.ring,
                BLACK.stroke_width(1),
            )))
            .map_err(|e| err(&e))?;
    }
    for (_, at) in &ep.exits {
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                *at,
                marks.exit,
                RGBColor(120, 120, 120).filled(),
            )))
            .map_err(|e| err(&e))?;
    }
    // The legend in its own column, level with the field's top.
    for (k, (label, style)) in entries.iter().enumerate() {
        let y = 60 + 20 * k as i32;
        legend
            .draw(&PathElement::new(vec![(6, y), (28, y)], *style))
            .map_err(|e| err(&e))?;
        legend
            .draw(&Text::new(label.clone(), (34, y - 7), (FAMILY, 12)))
            .map_err(|e| err(&e))?;
    }
    canvas.present().map_err(|e| err(&e))
}
