//! Fuzzes the scenario parser and the step function together: the input is a TOML scenario,
//! a zero byte, then little-endian f32 actions. A scenario must be refused with an error or
//! build an environment whose state and outputs stay finite under any actions (non-finite
//! ones are refused without moving anything).

#![no_main]

use libfuzzer_sys::fuzz_target;
use pursuit_sim::{PursuitEnv, ScenarioConfig};

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let Ok(text) = std::str::from_utf8(&data[..split]) else { return };
    let Ok(config) = ScenarioConfig::from_toml_str(text) else { return };
    let mut env = PursuitEnv::new(config).expect("a parsed scenario is valid");
    let n = env.n();
    let mut obs = vec![0.0f32; n * env.observation_dim()];
    let mut rewards = vec![0.0f32; n];
    env.reset_into(7, &mut obs).unwrap();
    let actions: Vec<f32> = data[split.saturating_add(1).min(data.len())..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    for chunk in actions.chunks(2 * n).take(200) {
        let a: Vec<f32> = chunk.iter().copied().cycle().take(2 * n).collect();
        match env.step_into(&a, &mut obs, &mut rewards) {
            Ok(outcome) => {
                assert!(obs.iter().chain(&rewards).all(|x| x.is_finite()));
                for u in env.pursuers().iter().chain(env.evaders()) {
                    assert!(u.x.is_finite() && u.y.is_finite() && u.v.is_finite());
                }
                if outcome.is_done() {
                    env.reset_into(8, &mut obs).unwrap();
                }
            }
            Err(_) => assert!(a.iter().any(|x| !x.is_finite())),
        }
    }
});
