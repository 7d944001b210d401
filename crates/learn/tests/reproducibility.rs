//! A seed reproduces a training run bit for bit: short M3DDPG and PSO-M3DDPG runs of the
//! paper-4v2 preset's learner must give the recorded digests of every episode's logged return
//! and of the trained actor's actions. The digests were recorded with the default build on an
//! AMD EPYC (Zen 3), where the same build also replayed the committed 3000-round results
//! (made on an earlier machine with another CPU) exactly; any change to the update's
//! arithmetic, the order of random draws or the env changes them. A change meant to leave
//! the numbers alone must pass this test unchanged; one that changes them on purpose records
//! new digests and says so.

use pursuit_learn::Training;
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::PursuitEnv;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// FNV-1a over the little-endian bytes of each word.
fn digest(words: &[u64]) -> u64 {
    words.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &w| {
        w.to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    })
}

/// The paper-4v2 preset with a budget of `episodes` (a few hundred updates), no periodic
/// evaluation and no checkpoints on the way.
fn short_paper_run(episodes: u64) -> RunConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/paper-4v2.toml");
    let mut run = RunConfig::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    run.train.episodes = episodes;
    run.train.warmup_steps = 300;
    run.train.eval_every = 0;
    run.train.checkpoint_every = 0;
    run
}

/// The bits of every logged episode's global return and env-step count, then of the learner's
/// deterministic actions on the first observations of 16 fixed episodes.
fn run_bits(algorithm: Algorithm, episodes: u64, dir: &Path) -> Vec<u64> {
    let run = short_paper_run(episodes);
    let mut trainer = Training::new(run.clone(), algorithm, 1, dir).unwrap();
    trainer
        .run(episodes, &AtomicBool::new(false), &mut |_| {})
        .unwrap();
    let log = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap();
    let mut bits = Vec::new();
    for line in log.lines() {
        let row: serde_json::Value = serde_json::from_str(line).unwrap();
        bits.push(row["global_reward"].as_f64().unwrap().to_bits());
        bits.push(row["env_steps"].as_u64().unwrap());
    }
    assert_eq!(log.lines().count() as u64, episodes, "one log line per episode");
    let mut env = PursuitEnv::new(run.scenario.clone()).unwrap();
    let n = env.n();
    let mut actions = vec![0.0f32; 2 * n];
    for seed in 0..16 {
        let obs = env.reset(seed).concat();
        trainer.m3ddpg().unwrap().act(&obs, 1, &mut actions).unwrap();
        bits.extend(actions.iter().map(|a| u64::from(a.to_bits())));
    }
    bits
}

/// The recorded digests hold for gemm's AVX2/FMA kernel, the one the default build runs on
/// any x86-64 CPU that has it. Another kernel (no FMA, ARM, or AVX-512 with the `avx512`
/// feature) rounds differently, so there the test says why it does not apply.
fn recorded_kernel() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        let avx512 = cfg!(feature = "avx512") && std::arch::is_x86_feature_detected!("avx512f");
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && !avx512
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

#[test]
fn a_seed_reproduces_the_recorded_training_runs() {
    if !recorded_kernel() {
        eprintln!("skipped: the digests were recorded with gemm's AVX2/FMA kernel, which this CPU or build does not run");
        return;
    }
    let m3ddpg_dir = tempfile::tempdir().unwrap();
    let pso_dir = tempfile::tempdir().unwrap();
    let got = [
        (
            "m3ddpg",
            digest(&run_bits(Algorithm::M3ddpg, 40, m3ddpg_dir.path())),
        ),
        (
            "pso-m3ddpg",
            digest(&run_bits(Algorithm::PsoM3ddpg, 40, pso_dir.path())),
        ),
    ];
    let want = [
        ("m3ddpg", 1_118_816_289_068_497_283u64),
        ("pso-m3ddpg", 11_502_537_552_098_500_259),
    ];
    assert_eq!(got, want);
}
