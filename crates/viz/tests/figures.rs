//! Figure content, not only files: a path per agent with one point per step record, the
//! axis labels and titles, and clear errors for truncated inputs.

use pursuit_viz::curves::Reference;
use pursuit_viz::render::{read_trajectories, render_episode};
use pursuit_viz::series::{Axis, Metric, RunLog};
use std::path::Path;

/// A hand-written 1-vs-1 episode: 4 steps, the evader caught at the last.
fn write_trajectory(path: &Path, truncate: bool) {
    let mut lines = vec![
        r#"{"kind":"header","version":1,"episode":0,"seed":5,"dt":1.0,"width":100.0,"height":80.0,"capture_radius":5.0,"detection_radius":10.0,"comm_range":50.0,"max_steps":10,"allocation_rule":"paper-eq4","pursuers":[{"id":"p0","speed_range":[1,2],"a_v_range":[-1,1],"a_alpha_range":[-0.5,0.5],"target":"e0","team":false}],"evaders":[{"id":"e0","speed_range":[1,2],"a_v_range":[-1,1],"a_alpha_range":[-0.5,0.5],"strategy":"straight"}],"advantage":[[1.0]]}"#.to_string(),
    ];
    for t in 0..=4 {
        let captured = if t == 4 {
            r#","captured":["e0"],"out_of_bounds":[]"#
        } else if t > 0 {
            r#","captured":[],"out_of_bounds":[]"#
        } else {
            ""
        };
        lines.push(format!(
            r#"{{"kind":"step","t":{t},"agents":[{{"id":"p0","x":{},"y":10.0,"v":2.0,"heading":0.0,"active":true}},{{"id":"e0","x":{},"y":12.0,"v":1.0,"heading":0.0,"active":{}}}]{captured}}}"#,
            10 + 10 * t,
            60 + t,
            t < 4
        ));
    }
    lines.push(r#"{"kind":"end","episode":0,"outcome":"success","steps":4}"#.to_string());
    let mut text = lines.join("\n");
    if truncate {
        text.truncate(text.len() - 30);
    }
    std::fs::write(path, text).unwrap();
}

fn polyline_point_counts(svg: &str, stroke: &str) -> Vec<usize> {
    svg.split("<polyline")
        .skip(1)
        .filter(|p| p.contains(&format!("stroke=\"{stroke}\"")) && p.contains("stroke-width=\"2\""))
        .map(|p| {
            let points = p.split("points=\"").nth(1).unwrap().split('"').next().unwrap();
            points.split_whitespace().count()
        })
        .collect()
}

#[test]
fn trajectory_picture_has_a_path_per_agent_with_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("t.jsonl");
    write_trajectory(&file, false);
    let episodes = read_trajectories(&file).unwrap();
    assert_eq!(episodes.len(), 1);
    assert_eq!(episodes[0].captures, vec![("e0".to_string(), (64.0, 12.0))]);
    let written = render_episode(&episodes[0], dir.path()).unwrap();
    assert!(written.iter().all(|p| p.exists()));
    let svg = std::fs::read_to_string(dir.path().join("episode-0.svg")).unwrap();
    // p0 in the first pursuer blue, e0 in the first evader red: 5 step records each (a
    // legend sample has 2 points).
    let p0 = polyline_point_counts(&svg, "#1F77B4");
    let e0 = polyline_point_counts(&svg, "#D62728");
    assert!(p0.contains(&5), "pursuer path points {p0:?}");
    assert!(e0.contains(&5), "evader path points {e0:?}");
    for text in [
        "x (m)",
        "y (m)",
        "p0 (hunts e0)",
        "e0 (straight)",
        "episode 0 (success)",
    ] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
}

#[test]
fn a_torn_trajectory_tail_is_read_past_and_a_damaged_line_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("t.jsonl");
    write_trajectory(&file, true);
    // What a kill mid-line leaves: the episode so far, unfinished.
    let episodes = read_trajectories(&file).unwrap();
    assert_eq!(episodes.len(), 1);
    assert_eq!(episodes[0].outcome, None);
    assert_eq!(episodes[0].paths[0].1.len(), 5);
    let text = std::fs::read_to_string(&file).unwrap();
    let damaged: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 2 {
                l.replace("\"x\":", "\"x\":\"east\",\"y0\":")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&file, damaged.join("\n") + "\n").unwrap();
    let err = read_trajectories(&file).unwrap_err().to_string();
    assert!(err.contains("t.jsonl") && err.contains("line 3"), "{err}");
}

fn write_run(dir: &Path, rows: usize, broken_last: bool) {
    std::fs::write(
        dir.join("config.toml"),
        "[pursuers]\ncount = 3\n[evaders]\ncount = 2\n",
    )
    .unwrap();
    let mut text = String::new();
    for k in 0..rows {
        text.push_str(&format!(
            "{{\"episode\":{k},\"env_steps\":{},\"mean_reward\":{k}.0,\"global_reward\":{},\"captures\":{},\"outcome\":\"failure\",\"weight_mean\":0.01,\"weight_var\":0.2,\"critic_loss\":null,\"actor_loss\":null,\"wall_s\":0.1,\"source\":\"learner\"}}\n",
            50 * (k + 1),
            3 * k,
            k % 3
        ));
    }
    if broken_last {
        text.push_str("{\"episode\":99,\"env_st");
    }
    std::fs::write(dir.join("episodes.jsonl"), text).unwrap();
}

#[test]
fn curves_of_a_hand_written_log_have_labels_and_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), 120, false);
    let run = RunLog::read(dir.path()).unwrap();
    assert_eq!(
        (run.preset.as_str(), run.evaders, run.rows.len()),
        ("3v2", 2, 120)
    );
    let out = dir.path().join("figs");
    let written = pursuit_viz::curves::plot_runs(&[run.clone(), run], &out, &[]).unwrap();
    // No evals.jsonl: no evaluation figures.
    assert_eq!(written.len(), 5 * 3 * 2, "5 metrics x 3 axes x (PNG, SVG)");
    let svg = std::fs::read_to_string(out.join("mean_reward_vs_rounds.svg")).unwrap();
    for text in [
        "training round (episode)",
        "mean individual reward per episode",
        "3v2",
        "mean of 2 runs",
    ] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    let svg = std::fs::read_to_string(out.join("capture_rate_vs_env_steps.svg")).unwrap();
    assert!(svg.contains("environment steps") && svg.contains("capture rate"));
}

#[test]
fn evaluations_are_drawn_against_wall_time_beside_reference_lines() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), 120, false);
    // Two evaluations, one with its wall time and one from before it was logged.
    std::fs::write(
        dir.path().join("evals.jsonl"),
        "{\"episode\":50,\"env_steps\":2550,\"episodes\":10,\"capture_rate\":0.3,\"success_rate\":0.1,\"mean_return\":1.0,\"best\":true,\"wall_s\":4.5}\n\
         {\"episode\":100,\"env_steps\":5050,\"episodes\":10,\"capture_rate\":0.45,\"success_rate\":0.2,\"mean_return\":2.0,\"best\":true}\n",
    )
    .unwrap();
    let run = RunLog::read(dir.path()).unwrap();
    assert_eq!(run.evals.len(), 2);
    let points = pursuit_viz::series::run_points(&run, Metric::EvalCapture, Axis::WallTime, 50);
    // The second takes the wall time of the episode it followed (every row has 0.1 s).
    assert_eq!(points, vec![(4.5, 0.3, 0.3), (0.1, 0.45, 0.45)]);
    let out = dir.path().join("figs");
    let reference = Reference {
        label: "interceptor".into(),
        value: 0.385,
    };
    let written = pursuit_viz::curves::plot_runs(&[run], &out, &[reference]).unwrap();
    assert_eq!(written.len(), 6 * 3 * 2, "6 metrics x 3 axes x (PNG, SVG)");
    let svg = std::fs::read_to_string(out.join("eval_capture_rate_vs_wall_s.svg")).unwrap();
    for text in ["wall-clock seconds", "periodic evaluation", "interceptor 0.385"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    // Reference lines belong to the capture figures only.
    let svg = std::fs::read_to_string(out.join("mean_reward_vs_wall_s.svg")).unwrap();
    assert!(!svg.contains("interceptor"));
}

#[test]
fn a_torn_last_line_is_read_past_and_a_damaged_one_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), 10, true);
    // What a kill mid-write leaves: the ten whole rows are read.
    assert_eq!(RunLog::read(dir.path()).unwrap().rows.len(), 10);
    let log = dir.path().join("episodes.jsonl");
    let text = std::fs::read_to_string(&log).unwrap();
    let damaged = text.replacen("\"episode\":3,", "\"episode\":", 1);
    std::fs::write(&log, damaged).unwrap();
    let err = RunLog::read(dir.path()).unwrap_err().to_string();
    assert!(err.contains("episodes.jsonl") && err.contains("line 4"), "{err}");
    std::fs::remove_file(dir.path().join("config.toml")).unwrap();
    let err = RunLog::read(dir.path()).unwrap_err().to_string();
    assert!(err.contains("config.toml"), "{err}");
}

/// A swarm's picture (256 vs 128 on a 4000 m field): no legend or hunt list, thin trails and
/// marks sized to the field, the counts in the title.
#[test]
fn a_swarm_picture_stays_legible() {
    use pursuit_viz::render::EpisodeTrace;
    let (n, m, side) = (256usize, 128usize, 4000.0);
    let mut paths = Vec::new();
    for i in 0..n + m {
        let id = if i < n {
            format!("p{i}")
        } else {
            format!("e{}", i - n)
        };
        let (x, y) = ((i % 20) as f64 * 190.0 + 50.0, (i / 20) as f64 * 190.0 + 50.0);
        paths.push((
            id,
            (0..30)
                .map(|t| (x + t as f64, y + 0.5 * t as f64))
                .collect::<Vec<_>>(),
        ));
    }
    let episode = EpisodeTrace {
        episode: 3,
        field: (side, side),
        capture_radius: 30.0,
        targets: (0..n).map(|i| (format!("p{i}"), format!("e{}", i % m))).collect(),
        strategies: (0..m).map(|j| (format!("e{j}"), "curve".to_string())).collect(),
        paths,
        captures: vec![("e0".to_string(), (500.0, 500.0))],
        exits: vec![("e1".to_string(), (4000.0, 100.0))],
        outcome: None,
    };
    let dir = tempfile::tempdir().unwrap();
    render_episode(&episode, dir.path()).unwrap();
    let svg = std::fs::read_to_string(dir.path().join("episode-3.svg")).unwrap();
    assert!(!svg.contains("(hunts"), "no per-agent legend");
    assert!(svg.contains("256 pursuers"), "the title counts the swarm");
    // The trails are the polylines of 30 points (the mesh and the crosses have 2).
    let trails: Vec<&str> = svg
        .split("<polyline")
        .skip(1)
        .filter(|p| {
            p.split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .split_whitespace()
                .count()
                == 30
        })
        .collect();
    assert_eq!(trails.len(), n + m, "one trail per UAV");
    assert!(
        trails.iter().all(|p| p.contains("stroke-width=\"1\"")),
        "thin trails"
    );
    let two_point = svg
        .split("<polyline")
        .skip(1)
        .filter(|p| p.contains("stroke-width=\"2\""))
        .count();
    assert_eq!(two_point, 0, "no legend samples (2 px lines)");
    // Start dots of the capture radius's size in pixels (30 m of 4000 m on 640: 5 at most).
    let radii: Vec<f64> = svg
        .split("<circle")
        .skip(1)
        .map(|c| {
            c.split("r=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap()
        })
        .collect();
    assert!(
        radii.len() > n + m && radii.iter().all(|&r| r <= 14.0),
        "{:?}",
        &radii[..4]
    );
    assert!(radii.iter().filter(|&&r| r <= 5.0).count() >= n + m);
}
