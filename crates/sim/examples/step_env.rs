//! A third party's first program on `pursuit-sim`: load a scenario (a preset file, or the
//! paper's 4-vs-2 when none is given), play a few episodes with the scripted interceptor, and
//! print each outcome; then step a small batch of environments with constant actions.
//!
//! ```sh
//! cargo run -p pursuit-sim --example step_env -- configs/paper-4v2.toml
//! ```

use pursuit_sim::{Policy, PursuitEnv, ScenarioConfig, ScriptedInterceptor, VecEnv};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = match std::env::args().nth(1) {
        Some(path) => {
            let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path}: {e}"))?;
            // A preset's [train] and [pso] sections configure the trainer: set them aside.
            let mut table: toml::Table = text.parse()?;
            table.remove("train");
            table.remove("pso");
            ScenarioConfig::from_toml_table(table)?
        }
        None => ScenarioConfig::paper(4, 2),
    };
    let mut env = PursuitEnv::new(config.clone())?;
    let (n, dim) = (env.n(), env.observation_dim());
    let mut policy = ScriptedInterceptor;
    let mut obs = vec![0.0f32; n * dim];
    let mut next = obs.clone();
    let mut rewards = vec![0.0f32; n];
    let mut actions = vec![0.0f32; 2 * n];
    for seed in 0..5 {
        env.reset_into(seed, &mut obs)?;
        let mut team_return = 0.0;
        loop {
            policy.act(&env.view(), &obs, &mut actions);
            let outcome = env.step_into(&actions, &mut next, &mut rewards)?;
            team_return += rewards.iter().sum::<f32>();
            std::mem::swap(&mut obs, &mut next);
            if outcome.is_done() {
                println!(
                    "episode {seed}: {} after {} steps, team return {team_return:.1}",
                    outcome.name(),
                    env.t()
                );
                break;
            }
        }
    }

    let mut batch = VecEnv::new(&config, 64, 1)?;
    let straight_ahead = [1.0f32, 0.0].repeat(batch.batch() * batch.n());
    let mut ended = 0;
    for _ in 0..200 {
        batch.step(&straight_ahead)?;
        ended += batch
            .terminated()
            .iter()
            .chain(batch.truncated())
            .filter(|&&d| d)
            .count();
    }
    println!("64 environments x 200 steps: {ended} episodes ended and were reset");
    Ok(())
}
