//! The self-contained HTML report: figures inlined as SVG, the evaluation table, the
//! configs, and animated replays (inline SVG and script, `assets/replay.js`), with no
//! network, external script or font. What could not be read is listed, not hidden.

pub use pursuit_runs::crossplay_file::{mean_interval, CrossplayGroup, CrossplayMatrix};

/// One row of the evaluation table.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalRow {
    /// What rows are aggregated by: the algorithm (`m3ddpg`) or the baseline (`scripted`).
    pub group: String,
    /// Run or baseline, e.g. `m3ddpg (seed 1)` or `scripted`.
    pub policy: String,
    /// `straight`, `curve`, `intelligent` or `mix`.
    pub strategy: String,
    /// Fraction of episodes with every evader caught.
    pub success_rate: f64,
    /// Fraction of evaders caught.
    pub capture_rate: f64,
    /// Fraction of episodes ended by an exit.
    pub failure_rate: f64,
    /// Mean steps of successful episodes.
    pub mean_steps_to_success: Option<f64>,
}

/// Everything a report shows.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Page title.
    pub title: String,
    /// A line under the title (budget, command).
    pub subtitle: String,
    /// (caption, SVG text) of each figure.
    pub figures: Vec<(String, String)>,
    /// The evaluation table.
    pub eval: Vec<EvalRow>,
    /// What the evaluation table's rows were flown on (episodes, seed, checkpoint), shown
    /// under its heading.
    pub eval_note: String,
    /// (name, TOML text) of each run's config.
    pub configs: Vec<(String, String)>,
    /// (caption, trajectory JSON Lines of one episode) of each replay.
    pub replays: Vec<(String, String)>,
    /// What could not be read, each a sentence naming the file.
    pub missing: Vec<String>,
    /// The two-sided game's cross-play matrix (`pursuit crossplay`), when given.
    pub crossplay: Option<CrossplayMatrix>,
    /// A league's state and iteration log (`pursuit league`), when given.
    pub league: Option<(crate::league::LeagueState, Vec<crate::league::LeagueRow>)>,
}

/// The heat map (a table whose cells are shaded from white, 0, to red, 1) and the grouped
/// table of a cross-play matrix.
fn crossplay_section(m: &CrossplayMatrix) -> String {
    let mut h = format!(
        "<h2>Cross-play</h2>\n<p>Share of evaders caught (captured or by the wall), every cell under the two-sided rules, {} episodes of seed {} per pairing. Rows: pursuers; columns: evaders.</p>\n<table class=\"heatmap\"><tr><th>pursuers \\ evaders</th>",
        m.episodes, m.seed
    );
    for e in &m.evaders {
        h.push_str(&format!("<th>{}</th>", escape(e)));
    }
    h.push_str("</tr>\n");
    for (p, row) in m.pursuers.iter().zip(&m.caught) {
        h.push_str(&format!("<tr><td>{}</td>", escape(p)));
        for &v in row {
            h.push_str(&crate::html::heat_cell(v));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<h3>By algorithm</h3>\n<table><tr><th>pursuers</th><th>evaders</th><th>pairings</th><th>caught (mean ± 95 %)</th></tr>\n");
    for g in &m.groups {
        // One pairing has no spread to show.
        let interval = if let Some(interval) = g.interval.filter(|_| g.cells > 1) {
            format!(" ± {interval:.3}")
        } else {
            String::new()
        };
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.3}{interval}</td></tr>\n",
            escape(&g.pursuers),
            escape(&g.evaders),
            g.cells,
            g.mean,
        ));
    }
    h.push_str("</table>\n");
    h
}

const REPLAY_SCRIPT: &str = include_str!("../assets/replay.js");

const STYLE: &str = "body{font-family:sans-serif;margin:24px;max-width:1100px}\
table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}td:first-child,td:nth-child(2){text-align:left}\
figure{margin:12px 0}figure svg{max-width:100%;height:auto}\
.replay{display:inline-block;margin:10px;vertical-align:top;border:1px solid #ccc;padding:8px}\
.replay-legend{font-size:12px;color:#333}.replay-legend text{font-size:12px}\
.marker.captured{fill:none;stroke:#000;stroke-width:3;r:9}.marker.captured.crowd{stroke-width:1;r:3}.missing{color:#a00}pre{background:#f6f6f6;padding:8px;overflow:auto;max-height:300px}";

pub use crate::html::escape;

/// The aggregated table (per group and strategy: mean and 95 % interval over its rows, the
/// row count) with every row folded below it.
fn eval_tables(rows: &[EvalRow], note: &str) -> String {
    let mut groups: Vec<&str> = Vec::new();
    let mut strategies: Vec<&str> = Vec::new();
    for r in rows {
        if !groups.contains(&r.group.as_str()) {
            groups.push(&r.group);
        }
        if !strategies.contains(&r.strategy.as_str()) {
            strategies.push(&r.strategy);
        }
    }
    let cell = |values: &[f64]| {
        let (m, hw) = mean_interval(values);
        if values.len() > 1 {
            format!("{m:.3} &plusmn; {hw:.3}")
        } else {
            format!("{m:.3}")
        }
    };
    let mut h = String::from(
        "<h2>Evaluation</h2>\n<p>Mean over runs with a 95 % interval (Student's t) where a group has several seeds; every run's own rows are folded below.</p>\n",
    );
    if !note.is_empty() {
        h.push_str(&format!("<p>{}</p>\n", escape(note)));
    }
    h.push_str(
        "<table><tr><th>policy</th><th>strategy</th><th>runs</th><th>success</th><th>capture</th><th>failure</th></tr>\n",
    );
    for g in &groups {
        for s in &strategies {
            let sel: Vec<&EvalRow> = rows
                .iter()
                .filter(|r| r.group == *g && r.strategy == *s)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let of = |f: fn(&EvalRow) -> f64| sel.iter().map(|r| f(r)).collect::<Vec<f64>>();
            h.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(g),
                escape(s),
                sel.len(),
                cell(&of(|r| r.success_rate)),
                cell(&of(|r| r.capture_rate)),
                cell(&of(|r| r.failure_rate)),
            ));
        }
    }
    h.push_str("</table>\n<details><summary>every run</summary>\n<table><tr><th>policy</th><th>strategy</th><th>success</th><th>capture</th><th>failure</th><th>mean steps to success</th></tr>\n");
    for r in rows {
        let steps = r
            .mean_steps_to_success
            .map_or("-".to_string(), |s| format!("{s:.1}"));
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{steps}</td></tr>\n",
            escape(&r.policy),
            escape(&r.strategy),
            r.success_rate,
            r.capture_rate,
            r.failure_rate
        ));
    }
    h.push_str("</table></details>\n");
    h
}

/// The report as one HTML document.
pub fn render_html(report: &Report) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    h.push_str(&format!(
        "<title>{}</title><style>{STYLE}</style></head><body>\n",
        escape(&report.title)
    ));
    // The note (budget, command) is the page's first line.
    h.push_str(&format!(
        "<p><b>{}</b></p>\n<h1>{}</h1>\n",
        escape(&report.subtitle),
        escape(&report.title)
    ));
    if !report.missing.is_empty() {
        h.push_str("<h2>Missing</h2><ul class=\"missing\">");
        for m in &report.missing {
            h.push_str(&format!("<li>{}</li>", escape(m)));
        }
        h.push_str("</ul>\n");
    }
    h.push_str(&eval_tables(&report.eval, &report.eval_note));
    if let Some(matrix) = &report.crossplay {
        h.push_str(&crossplay_section(matrix));
    }
    if let Some((state, rows)) = &report.league {
        h.push_str(&crate::league::league_section(state, rows));
    }
    if !report.replays.is_empty() {
        h.push_str("<h2>Replays</h2>\n");
        for (caption, jsonl) in &report.replays {
            h.push_str(&format!(
                "<div class=\"replay\"><div>{}</div><div class=\"replay-canvas\"></div>\
<button class=\"play\">play</button> speed <select class=\"speed\"><option value=\"0.5\">0.5x</option><option value=\"1\" selected>1x</option><option value=\"4\">4x</option></select> \
<input class=\"scrub\" type=\"range\" min=\"0\" value=\"0\"> <span class=\"step-counter\">step 0</span> <span class=\"events\"></span>\
<script type=\"application/jsonl\">{}</script></div>\n",
                escape(caption),
                jsonl.replace("</", "<\\/")
            ));
        }
    }
    h.push_str("<h2>Figures</h2>\n");
    for (caption, svg) in &report.figures {
        let body = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
        h.push_str(&format!(
            "<figure>{body}<figcaption>{}</figcaption></figure>\n",
            escape(caption)
        ));
    }
    h.push_str("<h2>Configs</h2>\n");
    for (name, text) in &report.configs {
        h.push_str(&format!("<h3>{}</h3><pre>{}</pre>\n", escape(name), escape(text)));
    }
    h.push_str(&format!("<script>{REPLAY_SCRIPT}</script>\n</body></html>\n"));
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crossplay_heat_map_shades_each_cell_by_its_value() {
        let report = Report {
            crossplay: Some(CrossplayMatrix {
                episodes: 50,
                seed: 7,
                pursuers: vec!["a".into(), "scripted".into()],
                evaders: vec!["a".into(), "flee".into()],
                caught: vec![vec![0.0, 1.0], vec![0.5, 0.25]],
                exit_episodes: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
                groups: vec![CrossplayGroup {
                    pursuers: "m3ddpg".into(),
                    evaders: "m3ddpg".into(),
                    cells: 1,
                    mean: 0.0,
                    interval: None,
                }],
            }),
            ..Report::default()
        };
        let html = render_html(&report);
        assert!(html.contains("<h2>Cross-play</h2>") && html.contains("50 episodes of seed 7"));
        assert!(html.contains("rgb(255,255,255)\">0.000"), "0 is white");
        assert!(html.contains("rgb(255,0,0)\">1.000"), "1 is red");
        assert!(html.contains("rgb(255,128,128)\">0.500"));
        assert!(
            html.contains("<td>m3ddpg</td><td>m3ddpg</td><td>1</td><td>0.000</td>"),
            "one pairing: no interval"
        );
        assert!(!html.contains("± 0.000"));
        assert!(!render_html(&Report::default()).contains("Cross-play"));
    }

    #[test]
    fn intervals_by_hand_and_groups_aggregate_seeds() {
        assert_eq!(mean_interval(&[0.4]), (0.4, 0.0));
        // mean 0.2, sample sd 0.1, n 3: 4.303 * 0.1 / sqrt(3).
        let (m, hw) = mean_interval(&[0.1, 0.2, 0.3]);
        assert!((m - 0.2).abs() < 1e-12 && (hw - 4.303 * 0.1 / 3f64.sqrt()).abs() < 1e-9);
        let row = |g: &str, p: &str, c: f64| EvalRow {
            group: g.into(),
            policy: p.into(),
            strategy: "mix".into(),
            success_rate: c / 2.0,
            capture_rate: c,
            failure_rate: 1.0 - c,
            mean_steps_to_success: Some(40.0),
        };
        let html = eval_tables(
            &[
                row("m3ddpg", "m3ddpg (seed 1)", 0.1),
                row("m3ddpg", "m3ddpg (seed 2)", 0.3),
                row("scripted", "scripted", 0.5),
            ],
            "100 episodes of seed 7 <per row>",
        );
        assert!(
            html.contains("<p>100 episodes of seed 7 &lt;per row&gt;</p>"),
            "the note, escaped: {html}"
        );
        assert!(html.contains("<td>m3ddpg</td><td>mix</td><td>2</td>"), "{html}");
        assert!(html.contains("0.200 &plusmn;"), "{html}");
        assert!(
            html.contains("<td>scripted</td><td>mix</td><td>1</td><td>0.250</td><td>0.500</td>"),
            "{html}"
        );
        assert!(html.contains("m3ddpg (seed 2)"));
    }

    #[test]
    fn report_is_self_contained_and_lists_what_is_missing() {
        let report = Report {
            title: "t <1>".into(),
            eval: vec![EvalRow {
                group: "scripted".into(),
                policy: "scripted".into(),
                strategy: "mix".into(),
                success_rate: 0.25,
                capture_rate: 0.5,
                failure_rate: 0.75,
                mean_steps_to_success: None,
            }],
            missing: vec!["runs/x/episodes.jsonl: line 3 is truncated".into()],
            replays: vec![("ep".into(), "{\"kind\":\"end\",\"note\":\"</script>\"}".into())],
            ..Report::default()
        };
        let html = render_html(&report);
        assert!(html.contains("t &lt;1&gt;") && html.contains("<td>0.250</td>"));
        assert!(html.contains("<details>"), "per-run rows are folded");
        assert!(html.contains("line 3 is truncated"));
        assert!(
            !html.contains("src=\"http") && !html.contains("<link"),
            "no external resources"
        );
        assert!(
            html.contains("<\\/script>"),
            "embedded data cannot close its script tag"
        );
    }
}
