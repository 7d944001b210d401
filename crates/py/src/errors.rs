//! The package's exceptions: subclasses of ValueError, so `except ValueError` catches them.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    _native,
    ConfigError,
    PyValueError,
    "A scenario file or override that cannot be used; the message names the key and value."
);
create_exception!(
    _native,
    ActionError,
    PyValueError,
    "An action of the wrong shape, or with a NaN or infinite number; the env is left unchanged."
);
create_exception!(
    _native,
    EpisodeOverError,
    PyValueError,
    "step() after the episode ended; call reset() first."
);

/// The Python exception for a refused step.
pub fn sim_error(e: pursuit_sim::SimError) -> PyErr {
    match e {
        pursuit_sim::SimError::EpisodeOver => EpisodeOverError::new_err(e.to_string()),
        other => ActionError::new_err(other.to_string()),
    }
}
