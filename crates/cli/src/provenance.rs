//! `pursuit provenance`: what made this binary's numbers, as one JSON object that the results
//! scripts attach to every data row (issue 42): the commit and whether the code was committed
//! (from build.rs), the build profile and features, the version, and the machine it runs on.
//! experiments/results_tables.py refuses rows of an unclean build and marks a table whose rows
//! come from more than one commit.

use serde::Serialize;

/// The record.
#[derive(Debug, Serialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` when the binary was built (`unknown` without git).
    pub commit: &'static str,
    /// No uncommitted change under crates/, Cargo.toml or Cargo.lock at build time.
    pub clean: bool,
    /// Cargo's profile (`release`, `debug`).
    pub profile: &'static str,
    /// The enabled cargo features of the binary (`avx512`, `cuda`), comma-separated.
    pub features: &'static str,
    /// The package version.
    pub version: &'static str,
    /// The machine: CPU model, logical cores, OS and architecture.
    pub machine: Machine,
}

/// Where the binary runs.
#[derive(Debug, Serialize)]
pub struct Machine {
    /// `/proc/cpuinfo`'s model name (empty where there is none).
    pub cpu: String,
    /// Logical cores the process may use.
    pub cores: usize,
    /// `linux x86_64`, say.
    pub os: String,
}

/// This binary's record.
pub fn provenance() -> Provenance {
    Provenance {
        commit: env!("PURSUIT_BUILD_COMMIT"),
        clean: env!("PURSUIT_BUILD_CLEAN") == "true",
        profile: env!("PURSUIT_BUILD_PROFILE"),
        features: env!("PURSUIT_BUILD_FEATURES"),
        version: env!("CARGO_PKG_VERSION"),
        machine: Machine {
            cpu: cpu_model(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            os: format!("{} {}", std::env::consts::OS, std::env::consts::ARCH),
        },
    }
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, model)| model.trim().to_string())
        })
        .unwrap_or_default()
}
