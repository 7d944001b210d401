//! The report's league section (`pursuit report --league DIR`): the empirical payoff matrix
//! as a heat map (white 0 to red 1, the share of evaders caught) with each member's
//! meta-strategy probability beside its row or under its column, and the exploitability
//! estimate per iteration as an inline SVG line chart (both best responses' gains and their
//! sum), drawn by hand so the page needs no script.

use crate::html::{escape, heat_cell};
pub use pursuit_runs::league_file::{LeagueRow, LeagueState};

/// The chart's size in pixels and its margins.
const WIDTH: f64 = 520.0;
const HEIGHT: f64 = 260.0;
const MARGIN: f64 = 44.0;

/// The heat map and the curve of a league.
pub fn league_section(state: &LeagueState, rows: &[LeagueRow]) -> String {
    let mut h = format!(
        "<h2>League</h2>\n<p>{} iterations after the self-play start; payoff cells are the share of evaders caught on {} episodes of seed {}; the meta-game's value is {:.3}. Rows: pursuer members, with their meta-strategy probability; columns: evader members.</p>\n<table class=\"heatmap\"><tr><th>pursuers \\ evaders</th>",
        state.iterations, state.request.payoff_episodes, state.request.payoff_seed, state.value
    );
    for (e, p) in state.evaders.iter().zip(&state.evader_strategy) {
        h.push_str(&format!("<th>{} ({p:.2})</th>", escape(e)));
    }
    h.push_str("</tr>\n");
    for ((name, row), p) in state
        .pursuers
        .iter()
        .zip(&state.payoff)
        .zip(&state.pursuer_strategy)
    {
        h.push_str(&format!("<tr><td>{} ({p:.2})</td>", escape(name)));
        for &v in row {
            h.push_str(&heat_cell(v));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    if !rows.is_empty() {
        h.push_str(&exploitability_chart(rows));
    }
    h
}

/// (x, y) of a point in the chart for iteration `k` of `last` and value `v` in [lo, hi].
fn point(k: f64, last: f64, v: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
    let x = MARGIN + (WIDTH - 2.0 * MARGIN) * if last > 1.0 { (k - 1.0) / (last - 1.0) } else { 0.5 };
    let y = HEIGHT - MARGIN - (HEIGHT - 2.0 * MARGIN) * (v - lo) / (hi - lo);
    (x, y)
}

/// The exploitability estimate and the two gains per iteration.
fn exploitability_chart(rows: &[LeagueRow]) -> String {
    let series: [(&str, &str, Vec<f64>); 3] = [
        (
            "exploitability",
            "#c00",
            rows.iter().map(|r| r.exploitability).collect(),
        ),
        (
            "pursuers' gain",
            "#06c",
            rows.iter().map(|r| r.pursuer_gain).collect(),
        ),
        (
            "evaders' gain",
            "#090",
            rows.iter().map(|r| r.evader_gain).collect(),
        ),
    ];
    let all = series.iter().flat_map(|s| s.2.iter().copied());
    let lo = all.clone().fold(0.0f64, f64::min);
    let hi = all.fold(lo + 1e-9, f64::max).max(lo + 0.05);
    let last = rows.len() as f64;
    let mut svg = format!(
        "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" viewBox=\"0 0 {WIDTH} {HEIGHT}\" font-family=\"sans-serif\" font-size=\"11\">\n"
    );
    let (x0, y0) = point(1.0, last, lo, (lo, hi));
    let (x1, y1) = point(last, last, hi, (lo, hi));
    svg.push_str(&format!(
        "<rect x=\"{MARGIN}\" y=\"{MARGIN}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>\n",
        WIDTH - 2.0 * MARGIN,
        HEIGHT - 2.0 * MARGIN
    ));
    let (_, zero) = point(1.0, last, 0.0, (lo, hi));
    svg.push_str(&format!(
        "<line x1=\"{MARGIN}\" x2=\"{}\" y1=\"{zero:.1}\" y2=\"{zero:.1}\" stroke=\"#ccc\"/>\n",
        WIDTH - MARGIN
    ));
    svg.push_str(&format!(
        "<text x=\"4\" y=\"{:.1}\">{hi:.2}</text><text x=\"4\" y=\"{:.1}\">{lo:.2}</text>\n",
        y1 + 4.0,
        y0 + 4.0
    ));
    svg.push_str(&format!(
        "<text x=\"{x0:.1}\" y=\"{:.1}\">1</text><text x=\"{x1:.1}\" y=\"{:.1}\">{}</text><text x=\"{:.1}\" y=\"{:.1}\">iteration</text>\n",
        HEIGHT - MARGIN + 14.0,
        HEIGHT - MARGIN + 14.0,
        rows.len(),
        WIDTH / 2.0 - 20.0,
        HEIGHT - 8.0
    ));
    for (k, (label, colour, values)) in series.iter().enumerate() {
        let points: Vec<String> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let (x, y) = point(i as f64 + 1.0, last, v, (lo, hi));
                format!("{x:.1},{y:.1}")
            })
            .collect();
        svg.push_str(&format!(
            "<polyline class=\"series\" points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>\n",
            points.join(" ")
        ));
        svg.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{colour}\">{label}</text>\n",
            MARGIN + 4.0 + 130.0 * k as f64,
            MARGIN - 8.0
        ));
    }
    svg.push_str("</svg><figcaption>The exploitability estimate per iteration: what each side's new best response gained over the previous meta-game value, and their sum.</figcaption></figure>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_runs::league_file::LeagueRequest;

    fn row(iteration: u64, pursuer_gain: f64, evader_gain: f64) -> LeagueRow {
        LeagueRow {
            iteration,
            members: iteration as usize + 1,
            payoff: vec![],
            pursuer_strategy: vec![],
            evader_strategy: vec![],
            value: 0.5,
            solver_gap: 0.0,
            pursuer_response: 0.5 + pursuer_gain,
            evader_response: 0.5 - evader_gain,
            pursuer_gain,
            evader_gain,
            exploitability: pursuer_gain + evader_gain,
            wall_s: 1.0,
        }
    }

    #[test]
    fn the_heat_map_shades_cells_and_the_chart_draws_three_series() {
        let state = LeagueState {
            request: LeagueRequest {
                algorithm: "maddpg".into(),
                seed: 1,
                init_episodes: 10,
                episodes: 5,
                payoff_episodes: 200,
                payoff_seed: 3,
            },
            iterations: 1,
            pursuers: vec!["init".into(), "pursuers-1".into()],
            evaders: vec!["init".into(), "evaders-1".into()],
            payoff: vec![vec![0.0, 1.0], vec![0.5, 0.25]],
            pursuer_strategy: vec![0.25, 0.75],
            evader_strategy: vec![1.0, 0.0],
            value: 0.4375,
        };
        let html = league_section(&state, &[row(1, 0.2, 0.1), row(2, 0.05, -0.02)]);
        assert!(html.contains("<td style=\"background:rgb(255,255,255)\">0.000</td>"));
        assert!(html.contains("<td style=\"background:rgb(255,0,0)\">1.000</td>"));
        assert!(html.contains("<td style=\"background:rgb(255,128,128)\">0.500</td>"));
        assert!(html.contains("<td>pursuers-1 (0.75)</td>") && html.contains("<th>init (1.00)</th>"));
        assert_eq!(html.matches("<polyline class=\"series\"").count(), 3);
        // The sum's first point (0.3) is the chart's top, its second (0.03) lower down.
        assert!(html.contains("points=\"44.0,44.0 476.0,"), "{html}");
    }
}
