//! `pursuit report` end to end, the replay driven in a real headless Chromium: after a
//! scripted advance (the page's `#step=N`), an agent's marker has moved and the step counter
//! changed, and a two-sided run's replay names its evaders learned. A run folder with a truncated
//! log line still gives a report that says so.

mod common;

use common::{pursuit, SMOKE};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser: `$CHROMIUM`, else Debian's `/usr/bin/chromium` (which `.ci/run` installs; a
/// test installs nothing). Without one the browser half of the test is skipped with a note,
/// unless `PURSUIT_REQUIRE_BROWSER=1` (set by `.ci/run`) makes its absence a failure.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    if path.exists() {
        return Some(path);
    }
    let required = std::env::var("PURSUIT_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "PURSUIT_REQUIRE_BROWSER=1 but no browser at {} (set CHROMIUM or run .ci/run, which installs Debian's chromium)",
        path.display()
    );
    eprintln!(
        "skipping the browser half of the replay test: no browser at {} (set CHROMIUM, or run .ci/run)",
        path.display()
    );
    None
}

fn dump_dom(browser: &Path, url: &str, profile: &Path) -> String {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--dump-dom", url])
        .output()
        .expect("chromium runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn attr<'a>(dom: &'a str, element_id: &str, name: &str) -> &'a str {
    let at = dom
        .find(&format!("id=\"{element_id}\""))
        .unwrap_or_else(|| panic!("no element {element_id}"));
    let tag_start = dom[..at].rfind('<').unwrap();
    let tag = &dom[tag_start..tag_start + dom[tag_start..].find('>').unwrap()];
    let key = format!("{name}=\"");
    let v = tag
        .find(&key)
        .unwrap_or_else(|| panic!("{element_id} has no {name}: {tag}"))
        + key.len();
    &tag[v..v + tag[v..].find('"').unwrap()]
}

fn counter(dom: &str) -> &str {
    let k = dom.find("class=\"step-counter\">").expect("a step counter") + "class=\"step-counter\">".len();
    &dom[k..k + dom[k..].find('<').unwrap()]
}

#[test]
fn report_replay_advances_in_a_real_browser() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    common::ok(&pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "m3ddpg",
        "--episodes",
        "12",
        "--out",
        run.to_str().unwrap(),
    ]));
    let html = dir.path().join("report.html");
    common::ok(&pursuit(&[
        "report",
        "--run",
        run.to_str().unwrap(),
        "--out",
        html.to_str().unwrap(),
        "--episodes",
        "5",
    ]));
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(text.contains("<h2>Evaluation</h2>") && text.contains("scripted") && text.contains("random"));
    assert!(text.contains("<svg") && !text.contains("src=\"http"));

    let Some(browser) = chromium() else {
        return;
    };
    let url = |step: u32| format!("file://{}#step={step}", html.display());
    let at0 = dump_dom(&browser, &url(0), &dir.path().join("profile0"));
    let at3 = dump_dom(&browser, &url(3), &dir.path().join("profile3"));
    assert!(counter(&at0).starts_with("step 0 /"), "{}", counter(&at0));
    assert!(counter(&at3).starts_with("step 3 /"), "{}", counter(&at3));
    let moved = (attr(&at0, "marker-0-p0", "cx"), attr(&at0, "marker-0-p0", "cy"))
        != (attr(&at3, "marker-0-p0", "cx"), attr(&at3, "marker-0-p0", "cy"));
    assert!(moved, "pursuer marker did not move between step 0 and step 3");
    // The capture radius ring follows the pursuer, the trail grows, the legend is there.
    assert_eq!(attr(&at3, "ring-0-p0", "cx"), attr(&at3, "marker-0-p0", "cx"));
    assert_eq!(attr(&at3, "aim-0-p0", "x1"), attr(&at3, "marker-0-p0", "cx"));
    let points = |dom: &str| attr(dom, "trail-0-p0", "points").split(' ').count();
    assert_eq!(
        (points(&at0), points(&at3)),
        (1, 4),
        "one trail point per step so far"
    );
    assert!(
        at3.contains("capture radius") && at3.contains("evader"),
        "no legend"
    );
}

#[test]
fn report_on_a_damaged_run_says_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    common::ok(&pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "maddpg",
        "--episodes",
        "5",
        "--out",
        run.to_str().unwrap(),
    ]));
    // A damaged row in the middle (a torn last line, what a kill leaves, is read past).
    let log = run.join("episodes.jsonl");
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[4] = &lines[4][..lines[4].len() - 20];
    lines.push(r#"{"episode":5,"env_st"#);
    std::fs::write(&log, lines.join("\n")).unwrap();
    let html = dir.path().join("report.html");
    common::ok(&pursuit(&[
        "report",
        "--run",
        run.to_str().unwrap(),
        "--run",
        "/no/such/run",
        "--out",
        html.to_str().unwrap(),
        "--episodes",
        "2",
    ]));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<h2>Missing</h2>"));
    assert!(
        page.contains("episodes.jsonl") && page.contains("line 5"),
        "the damaged line is named"
    );
    assert!(page.contains("/no/such/run"), "the missing run is named");
}

#[test]
fn a_two_sided_report_replays_learned_evaders_marked_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::repo_root().join(SMOKE)).unwrap();
    let text = text
        .replace("[pursuers]\ncount = 1", "[pursuers]\ncount = 2")
        .replace(
            "[evaders]\ncount = 1",
            "[evaders]\npolicy = \"learned\"\ncount = 1",
        );
    let config = dir.path().join("duel.toml");
    std::fs::write(&config, text).unwrap();
    let run = dir.path().join("run");
    common::ok(&pursuit(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--algo",
        "maddpg",
        "--episodes",
        "6",
        "--out",
        run.to_str().unwrap(),
        "--set",
        "train.warmup_steps=100",
    ]));
    let html = dir.path().join("report.html");
    common::ok(&pursuit(&[
        "report",
        "--run",
        run.to_str().unwrap(),
        "--out",
        html.to_str().unwrap(),
        "--episodes",
        "2",
    ]));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("two-sided: the pursuers of"), "no two-sided replay");
    let Some(browser) = chromium() else {
        return;
    };
    let dom = dump_dom(
        &browser,
        &format!("file://{}", html.display()),
        &dir.path().join("profile"),
    );
    assert!(
        dom.contains("evader (learned)"),
        "the learned evaders are not marked in the replay legend"
    );
}
