//! Where the learner's networks live: `cpu` (the default, with the native update) or
//! `cuda` / `cuda:N`, candle's CUDA backend, which needs a build with the `cuda` feature
//! (`cargo build --release --features cuda`, and with it the CUDA toolkit). The default
//! build compiles the same code against candle's stand-in backend, which refuses to open a
//! CUDA device; this module turns that refusal into a message that says what to do.

use crate::error::{LearnError, Result};
/// candle's device type, re-exported so that callers need no candle dependency of their own.
pub use candle_core::Device;

/// The device named `name`: `cpu`, `cuda` (ordinal 0) or `cuda:N`.
pub fn parse_device(name: &str) -> Result<Device> {
    let bad = |reason: &str| LearnError::Device {
        name: name.to_string(),
        reason: reason.to_string(),
    };
    match name {
        "cpu" => Ok(Device::Cpu),
        _ => {
            let ordinal = match name.strip_prefix("cuda") {
                Some("") => 0,
                Some(rest) => rest
                    .strip_prefix(':')
                    .and_then(|n| n.parse::<usize>().ok())
                    .ok_or_else(|| bad("expected cpu, cuda or cuda:N"))?,
                None => return Err(bad("expected cpu, cuda or cuda:N")),
            };
            Device::new_cuda(ordinal).map_err(|e| match e {
                candle_core::Error::NotCompiledWithCudaSupport => bad(
                    "this build has no CUDA support: rebuild with `cargo build --release --features cuda` (needs the CUDA toolkit)",
                ),
                other => bad(&format!("cannot open the CUDA device: {other}")),
            })
        }
    }
}

/// How a device is named in output: `cpu`, `cuda:N`.
pub fn device_name(device: &Device) -> String {
    match device.location() {
        candle_core::DeviceLocation::Cpu => "cpu".to_string(),
        candle_core::DeviceLocation::Cuda { gpu_id } => format!("cuda:{gpu_id}"),
        candle_core::DeviceLocation::Metal { gpu_id } => format!("metal:{gpu_id}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_is_the_cpu_and_bad_names_are_refused() {
        assert!(parse_device("cpu").unwrap().is_cpu());
        for bad in ["gpu", "cuda:x", "cuda-1", ""] {
            let message = parse_device(bad).unwrap_err().to_string();
            assert!(
                message.contains("--device") && message.contains("cuda:N"),
                "{bad}: {message}"
            );
        }
    }

    #[cfg(not(feature = "cuda"))]
    #[test]
    fn a_cpu_build_says_how_to_get_cuda() {
        let message = parse_device("cuda").unwrap_err().to_string();
        assert!(message.contains("--features cuda"), "{message}");
    }
}
