//! The two-sided game from the command line: `train` on a learned-evader scenario, `eval`
//! cross-play (`--pursuers/--evaders`, a baseline against learned evaders, learned pursuers
//! against the manoeuvres and against the scripted flee evader, two-sided trajectories and
//! their pictures), the `crossplay` matrix and `exploit`, on two tiny runs; and a tiny
//! `league`: its meta-strategy under `eval`, `crossplay` and `exploit`, its resume, and the
//! refusals.

mod common;

use common::{ok, pursuit, tiny_duel};
use serde_json::Value;

#[test]
fn cross_play_of_two_tiny_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tiny_duel(tmp.path());
    let runs: Vec<String> = (1..=2)
        .map(|s| tmp.path().join(format!("r{s}")).display().to_string())
        .collect();
    for (s, run) in runs.iter().enumerate() {
        let seed = (s + 1).to_string();
        ok(&pursuit(&[
            "train",
            "--config",
            &config,
            "--algo",
            "m3ddpg",
            "--seed",
            &seed,
            "--episodes",
            "12",
            "--out",
            run,
            "--set",
            "train.warmup_steps=100",
        ]));
    }
    let line = |args: &[&str]| -> Value { serde_json::from_str(ok(&pursuit(args)).trim()).unwrap() };
    let ab = line(&[
        "eval",
        "--pursuers",
        &runs[0],
        "--evaders",
        &runs[1],
        "--episodes",
        "30",
        "--seed",
        "5",
    ]);
    assert_eq!(ab["episodes"], 30);
    let caught = ab["caught_rate"].as_f64().unwrap();
    let parts = ab["capture_rate"].as_f64().unwrap() + ab["exit_rate"].as_f64().unwrap();
    assert!(
        (caught - parts).abs() < 1e-9 && (0.0..=1.0).contains(&caught),
        "{ab}"
    );
    let scripted = line(&[
        "eval",
        "--config",
        &config,
        "--policy",
        "scripted",
        "--evaders",
        &runs[1],
        "--episodes",
        "30",
        "--seed",
        "5",
    ]);
    assert_eq!(scripted["pursuers"], "scripted");
    // The run's pursuers against the scripted manoeuvres: the one-sided game's line.
    let mix = line(&[
        "eval",
        "--pursuers",
        &runs[0],
        "--strategy",
        "mix",
        "--episodes",
        "30",
        "--seed",
        "5",
    ]);
    assert_eq!(mix["strategy"], "mix");
    let flee = line(&[
        "eval",
        "--pursuers",
        &runs[0],
        "--evaders",
        "flee",
        "--episodes",
        "30",
        "--seed",
        "5",
    ]);
    assert_eq!(flee["evaders"], "flee");

    // Two-sided trajectories: learned evaders are labelled so, and the pictures draw them.
    let traj = tmp.path().join("duel.jsonl");
    let traj_line = line(&[
        "eval",
        "--pursuers",
        &runs[0],
        "--evaders",
        &runs[1],
        "--episodes",
        "2",
        "--seed",
        "5",
        "--trajectories",
        traj.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&traj).unwrap();
    let records: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let headers: Vec<&Value> = records.iter().filter(|r| r["kind"] == "header").collect();
    assert_eq!(headers.len(), 2);
    assert!(
        headers.iter().all(|h| h["evaders"][0]["strategy"] == "learned"),
        "{text}"
    );
    let ends: Vec<&Value> = records.iter().filter(|r| r["kind"] == "end").collect();
    let mean_steps: f64 = ends.iter().map(|e| e["steps"].as_f64().unwrap()).sum::<f64>() / 2.0;
    assert_eq!(
        mean_steps,
        traj_line["mean_steps"].as_f64().unwrap(),
        "the file holds the line's episodes"
    );
    let pictures = tmp.path().join("pictures");
    ok(&pursuit(&[
        "render",
        "--trajectories",
        traj.to_str().unwrap(),
        "--out",
        pictures.to_str().unwrap(),
    ]));
    let svg = std::fs::read_dir(&pictures)
        .unwrap()
        .map(|f| f.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "svg"))
        .unwrap();
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(
        svg.contains("e0 (learned)"),
        "the picture's legend marks the learned evader"
    );

    let out = tmp.path().join("matrix");
    let table = line(&[
        "crossplay",
        "--run",
        &runs[0],
        "--run",
        &runs[1],
        "--episodes",
        "30",
        "--seed",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let matrix = table["caught"].as_array().unwrap();
    assert_eq!(
        table["pursuers"].as_array().unwrap().len(),
        4,
        "two runs, scripted and random"
    );
    assert_eq!(table["evaders"].as_array().unwrap().len(), 3, "two runs and flee");
    // Each cell is the same game as the eval line of that pairing.
    assert_eq!(matrix[0][1].as_f64().unwrap(), caught);
    assert_eq!(
        matrix[2][1].as_f64().unwrap(),
        scripted["caught_rate"].as_f64().unwrap()
    );
    // The scripted column is the two-sided game too: the flee evader's eval line.
    assert_eq!(
        matrix[0][2].as_f64().unwrap(),
        flee["caught_rate"].as_f64().unwrap()
    );
    let csv = std::fs::read_to_string(out.with_extension("csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(out.with_extension("json").exists());
    let m3ddpg = table["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["pursuers"] == "m3ddpg" && g["evaders"] == "m3ddpg")
        .unwrap();
    assert_eq!(m3ddpg["cells"], 4);

    // exploit: the frozen side flies exactly the source's actor after the opponent trained,
    // and its score against its own opponent is the eval line of that pairing.
    for (side, frozen_flag) in [("evaders", "--evaders"), ("pursuers", "--pursuers")] {
        let out = tmp.path().join(format!("exploit-{side}")).display().to_string();
        let report = line(&[
            "exploit",
            "--run",
            &runs[0],
            "--side",
            side,
            "--episodes",
            "15",
            "--out",
            &out,
            "--eval-episodes",
            "20",
            "--eval-seed",
            "9",
            "--eval-every",
            "5",
        ]);
        let own = line(&[
            "eval",
            "--pursuers",
            &runs[0],
            "--evaders",
            &runs[0],
            "--episodes",
            "20",
            "--seed",
            "9",
        ]);
        let own_caught = own["caught_rate"].as_f64().unwrap();
        let expected = if side == "pursuers" {
            own_caught
        } else {
            1.0 - own_caught
        };
        assert!(
            (report["score_against_own_opponent"].as_f64().unwrap() - expected).abs() < 1e-12,
            "{report}"
        );
        let rounds = report["rounds"].as_u64().unwrap();
        assert!((5..=15).contains(&rounds), "{report}");
        assert!(
            ["cap", "plateau"].contains(&report["stopped_by"].as_str().unwrap()),
            "{report}"
        );
        assert_eq!(
            report["periodic"].as_array().unwrap().len() as u64,
            rounds / 5,
            "{report}"
        );
        let interval = report["final_score_interval"].as_f64().unwrap();
        assert!(interval.is_finite() && interval >= 0.0, "{report}");
        assert!(std::path::Path::new(&out).join("exploit.json").exists());
        // The frozen side of the exploit run against the source's other side = the source itself.
        let (p, e) = if frozen_flag == "--evaders" {
            (&runs[0], &out)
        } else {
            (&out, &runs[0])
        };
        let frozen = line(&[
            "eval",
            "--pursuers",
            p,
            "--evaders",
            e,
            "--episodes",
            "20",
            "--seed",
            "9",
        ]);
        assert_eq!(
            frozen["caught_rate"], own["caught_rate"],
            "the {side} stayed frozen"
        );
    }

    // A one-sided run has no evaders to play.
    let one_sided = tmp.path().join("one").display().to_string();
    ok(&pursuit(&[
        "train",
        "--config",
        common::SMOKE,
        "--algo",
        "maddpg",
        "--episodes",
        "3",
        "--out",
        &one_sided,
    ]));
    let err = pursuit(&[
        "eval",
        "--pursuers",
        &runs[0],
        "--evaders",
        &one_sided,
        "--episodes",
        "3",
    ]);
    assert!(!err.status.success());
    let text = String::from_utf8_lossy(&err.stderr);
    assert!(
        text.contains("no trained evaders") && text.contains("one"),
        "{text}"
    );
}

#[test]
fn a_tiny_league_from_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tiny_duel(tmp.path());
    let league = tmp.path().join("league").display().to_string();
    // The league of these budgets; `warmup` set apart makes another config.
    let grow = |iterations: &str, warmup: &str| {
        let warmup = format!("train.warmup_steps={warmup}");
        pursuit(&[
            "league",
            "--config",
            &config,
            "--out",
            &league,
            "--iterations",
            iterations,
            "--episodes",
            "6",
            "--init-episodes",
            "10",
            "--payoff-episodes",
            "10",
            "--set",
            &warmup,
        ])
    };
    let first = ok(&grow("1", "100"));
    let rows: Vec<Value> = first.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(rows.len(), 2, "one iteration row and the state: {first}");
    assert_eq!(rows[0]["iteration"], 1);
    // Extending the finished league to two iterations trains only the second.
    let second = ok(&grow("2", "100"));
    let state: Value = serde_json::from_str(second.lines().last().unwrap()).unwrap();
    assert_eq!(state["iterations"], 2);
    assert_eq!(state["payoff"].as_array().unwrap().len(), 3);
    let log = std::fs::read_to_string(std::path::Path::new(&league).join("league.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 2);

    let line = |args: &[&str]| -> Value { serde_json::from_str(ok(&pursuit(args)).trim()).unwrap() };
    // The meta-strategy plays like a run, on either side.
    let vs_flee = line(&[
        "eval",
        "--pursuers",
        &league,
        "--evaders",
        "flee",
        "--episodes",
        "10",
    ]);
    assert_eq!(vs_flee["episodes"], 10);
    let own = line(&[
        "eval",
        "--pursuers",
        &league,
        "--evaders",
        &league,
        "--episodes",
        "10",
    ]);
    assert!((0.0..=1.0).contains(&own["caught_rate"].as_f64().unwrap()));
    let table = line(&[
        "crossplay",
        "--run",
        &league,
        "--episodes",
        "5",
        "--out",
        tmp.path().join("m").to_str().unwrap(),
    ]);
    assert_eq!(table["groups"][0]["pursuers"], "league");
    let exploit = line(&[
        "exploit",
        "--run",
        &league,
        "--side",
        "pursuers",
        "--episodes",
        "6",
        "--eval-every",
        "3",
        "--eval-episodes",
        "10",
        "--out",
        tmp.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(exploit["rounds"], 6);
    let check = line(&[
        "value-check",
        "--run",
        tmp.path().join("x").to_str().unwrap(),
        "--episodes",
        "2",
    ]);
    assert!(
        check["rows"].as_u64().unwrap() > 0,
        "value-check reads an exploit's critics: {check}"
    );

    // The report: the payoff heat map, the exploitability curve, two-sided replays.
    let page = tmp.path().join("report.html");
    ok(&pursuit(&[
        "report",
        "--run",
        &format!("{league}/init"),
        "--league",
        &league,
        "--episodes",
        "2",
        "--out",
        page.to_str().unwrap(),
    ]));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.contains("<h2>League</h2>") && html.contains("pursuers-2 ("),
        "{html}"
    );
    assert_eq!(html.matches("<polyline class=\"series\"").count(), 3);
    assert!(
        html.contains("Each row: 2 episodes per strategy, evaluation seed 4000000"),
        "the report states its episodes"
    );
    assert!(html.contains("two-sided: the pursuers of"));
    assert!(html.contains("\\\"strategy\\\":\\\"learned\\\"") || html.contains("\"strategy\":\"learned\""));
    // A league alone is a report too; a league given as a run is refused with the flag to use.
    let alone = tmp.path().join("league-report.html");
    ok(&pursuit(&[
        "report",
        "--league",
        &league,
        "--episodes",
        "2",
        "--out",
        alone.to_str().unwrap(),
    ]));
    assert!(std::fs::read_to_string(&alone)
        .unwrap()
        .contains("<h2>League</h2>"));
    assert!(
        tmp.path().join("league-report.figures").is_dir(),
        "the figures' folder --help names"
    );
    let wrong = pursuit(&[
        "report",
        "--run",
        &league,
        "--out",
        tmp.path().join("w.html").to_str().unwrap(),
    ]);
    assert!(!wrong.status.success());
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("give it as --league"));

    // Refusals, each naming the thing; nothing of the league is touched.
    let before = std::fs::read_to_string(std::path::Path::new(&league).join("league.json")).unwrap();
    let err = pursuit(&["eval", "--pursuers", &league, "--episodes", "3"]);
    assert!(!err.status.success());
    assert!(String::from_utf8_lossy(&err.stderr).contains("is a league"));
    let other = grow("2", "200");
    assert!(!other.status.success());
    assert!(
        String::from_utf8_lossy(&other.stderr).contains("another config"),
        "{other:?}"
    );
    let one_sided = pursuit(&[
        "league",
        "--config",
        common::SMOKE,
        "--out",
        tmp.path().join("l1").to_str().unwrap(),
        "--iterations",
        "1",
        "--episodes",
        "3",
    ]);
    assert!(!one_sided.status.success());
    assert!(
        String::from_utf8_lossy(&one_sided.stderr).contains("evaders.policy"),
        "{one_sided:?}"
    );
    assert!(!tmp.path().join("l1").exists(), "a refused league writes nothing");
    let after = std::fs::read_to_string(std::path::Path::new(&league).join("league.json")).unwrap();
    assert_eq!(before, after);
}

#[test]
fn a_run_a_league_and_an_exploit_each_keep_to_a_folder_of_their_own() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tiny_duel(tmp.path());
    let run = tmp.path().join("run").display().to_string();
    let train = |out: &str| {
        pursuit(&[
            "train",
            "--config",
            &config,
            "--algo",
            "maddpg",
            "--episodes",
            "4",
            "--out",
            out,
            "--set",
            "train.warmup_steps=50",
        ])
    };
    ok(&train(&run));
    let before: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let refused = |output: std::process::Output, expect: &str| {
        assert!(!output.status.success());
        let text = String::from_utf8_lossy(&output.stderr);
        assert!(text.contains(expect), "{text}");
    };
    // A league or an exploit into a run folder: refused before anything is written.
    refused(
        pursuit(&[
            "league",
            "--config",
            &config,
            "--out",
            &run,
            "--iterations",
            "1",
            "--episodes",
            "4",
        ]),
        "is a run folder, not a league folder",
    );
    let league_source = tmp.path().join("league");
    std::fs::create_dir(&league_source).unwrap();
    refused(
        pursuit(&[
            "exploit",
            "--run",
            &run,
            "--side",
            "pursuers",
            "--episodes",
            "4",
            "--out",
            &run,
        ]),
        "is a run folder, not an exploit folder",
    );
    let after: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(before, after, "nothing was added to the run folder");
    ok(&pursuit(&["eval", "--run", &run, "--episodes", "2"]));
    // The critics of both teams against their returns, in the units they learn in.
    let check: Value =
        serde_json::from_str(ok(&pursuit(&["value-check", "--run", &run, "--episodes", "2"])).trim())
            .unwrap();
    assert!(
        check["rows"].as_u64().unwrap() > 0 && check["reward_scale"].as_f64().is_some(),
        "{check}"
    );
    // Flown on a swarm preset, the refusal names the real cause: its evaders learned.
    let swarm = pursuit(&[
        "eval",
        "--run",
        &run,
        "--config",
        "configs/swarm-16v8.toml",
        "--episodes",
        "1",
    ]);
    assert!(!swarm.status.success());
    let text = String::from_utf8_lossy(&swarm.stderr);
    assert!(text.contains("trained both teams"), "{text}");
    // A run into a league's folder, or into a folder of other files: refused too.
    std::fs::write(league_source.join("league-request.json"), "{}").unwrap();
    refused(
        train(league_source.to_str().unwrap()),
        "is a league folder, not a run folder",
    );
    let notes = tmp.path().join("notes");
    std::fs::create_dir(&notes).unwrap();
    std::fs::write(notes.join("todo.txt"), "x").unwrap();
    refused(train(notes.to_str().unwrap()), "a folder of other files");
}
