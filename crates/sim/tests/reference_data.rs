//! Checks against cases computed independently of the project (copied from the shared test
//! data): eq. 2 steps with clipping, Apollonius circles, eq. 4 advantages and optimal
//! allocation values.

use pursuit_sim::allocation::{advantage, apollonius_circle, optimal_assignment};
use pursuit_sim::dynamics::{step_eq2, Limits, UavState};
use pursuit_sim::AllocationRule;
use serde_json::Value;

fn load(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("test data present")).expect("valid JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn pair(v: &Value) -> [f64; 2] {
    [f(&v[0]), f(&v[1])]
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
        "{what}: got {a}, expected {b}"
    );
}

#[test]
fn eq2_steps_match_reference() {
    let data = load("eq2_steps.json");
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 40);
    for (k, case) in cases.iter().enumerate() {
        let limits = Limits {
            speed: pair(&case["speed_range"]),
            a_v: pair(&case["a_v_range"]),
            a_alpha: pair(&case["a_alpha_range"]),
        };
        let s = &case["state"];
        let mut state = UavState {
            x: f(&s["x"]),
            y: f(&s["y"]),
            v: f(&s["v"]),
            heading: f(&s["heading"]),
        };
        let req = &case["action_requested"];
        let applied = step_eq2(
            &mut state,
            f(&req["a_v"]),
            f(&req["a_alpha"]),
            &limits,
            f(&case["dt"]),
        );
        let exp = &case["action_applied"];
        close(applied.0, f(&exp["a_v"]), &format!("case {k} applied a_v"));
        close(
            applied.1,
            f(&exp["a_alpha"]),
            &format!("case {k} applied a_alpha"),
        );
        let next = &case["next"];
        close(state.x, f(&next["x"]), &format!("case {k} x"));
        close(state.y, f(&next["y"]), &format!("case {k} y"));
        close(state.v, f(&next["v"]), &format!("case {k} v"));
        close(state.heading, f(&next["heading"]), &format!("case {k} heading"));
    }
}

#[test]
fn apollonius_circles_advantages_and_optimal_values_match_reference() {
    let data = load("allocation.json");
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 30);
    let (mut slow, mut fast) = (0, 0);
    for (k, case) in cases.iter().enumerate() {
        let pursuers = case["pursuers"].as_array().unwrap();
        let evaders = case["evaders"].as_array().unwrap();
        let (n, m) = (pursuers.len(), evaders.len());
        let mut adv = Vec::with_capacity(n * m);
        for (i, p) in pursuers.iter().enumerate() {
            for (j, e) in evaders.iter().enumerate() {
                let pos = [f(&p["x"]), f(&p["y"])];
                let c = apollonius_circle(pos, f(&p["v"]), [f(&e["x"]), f(&e["y"])], f(&e["v"]));
                let exp = &case["circles"][i][j];
                close(c.k, f(&exp["k"]), &format!("case {k} ({i},{j}) k"));
                close(
                    c.centre[0],
                    f(&exp["centre"][0]),
                    &format!("case {k} ({i},{j}) centre x"),
                );
                close(
                    c.centre[1],
                    f(&exp["centre"][1]),
                    &format!("case {k} ({i},{j}) centre y"),
                );
                close(c.radius, f(&exp["radius"]), &format!("case {k} ({i},{j}) radius"));
                let x = advantage(AllocationRule::PaperEq4, pos, &c);
                close(x, f(&exp["advantage_eq4"]), &format!("case {k} ({i},{j}) X"));
                close(
                    x,
                    f(&case["advantage"][i][j]),
                    &format!("case {k} ({i},{j}) matrix X"),
                );
                if c.k < 1.0 {
                    slow += 1;
                } else {
                    fast += 1;
                }
                adv.push(x);
            }
        }
        let target = optimal_assignment(&adv, n, m);
        assert!(
            (0..m).all(|j| target.contains(&j)),
            "case {k}: every evader needs a pursuer"
        );
        let value: f64 = (0..n).map(|i| adv[i * m + target[i]]).sum();
        close(
            value,
            f(&case["optimal_value"]),
            &format!("case {k} optimal value"),
        );
    }
    assert!(slow > 0 && fast > 0, "reference covers k < 1 and k > 1");
}
