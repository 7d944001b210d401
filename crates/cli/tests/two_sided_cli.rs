//! The two-sided game from the command line: `train` on a learned-evader scenario, `eval`
//! cross-play (`--pursuers/--evaders`, a baseline against learned evaders, learned pursuers
//! against the manoeuvres) and the `crossplay` matrix, on two tiny runs.

mod common;

use common::{ok, pursuit};
use serde_json::Value;

fn tiny_duel(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(common::repo_root().join(common::SMOKE)).unwrap();
    let text = text.replace("[pursuers]\ncount = 1", "[pursuers]\ncount = 2");
    let text = text.replace(
        "[evaders]\ncount = 1",
        "[evaders]\npolicy = \"learned\"\ncount = 1",
    );
    let path = dir.join("duel.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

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
    assert_eq!(table["evaders"].as_array().unwrap().len(), 3, "two runs and mix");
    // Each cell is the same game as the eval line of that pairing.
    assert_eq!(matrix[0][1].as_f64().unwrap(), caught);
    assert_eq!(
        matrix[2][1].as_f64().unwrap(),
        scripted["caught_rate"].as_f64().unwrap()
    );
    assert_eq!(
        matrix[0][2].as_f64().unwrap(),
        mix["capture_rate"].as_f64().unwrap()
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
        assert!(report["worst_case"].as_f64().unwrap() <= report["final_score"].as_f64().unwrap());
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
