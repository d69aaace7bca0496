//! The module-level functions of `_core`, and the thread pool every
//! engine steps in.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// The thread pool the engine steps in. None = rayon's global pool, which
/// follows RAYON_NUM_THREADS.
static POOL: Mutex<Option<Arc<rayon::ThreadPool>>> = Mutex::new(None);

/// Run `f` on the configured pool. A panic inside the core is caught here
/// and returned as an error message, so it never crosses into Python as a
/// crash.
pub fn in_pool<T: Send>(f: impl FnOnce() -> T + Send) -> Result<T, String> {
    let pool = POOL.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || match pool {
        Some(p) => p.install(f),
        None => f(),
    }));
    r.map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "unknown panic".into())
    })
}

pub fn internal(msg: String) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("dropsph internal error (please report): {msg}"))
}

/// Set the number of worker threads used by every simulation.
#[pyfunction]
pub fn set_num_threads(n: usize) -> PyResult<()> {
    if n == 0 {
        return Err(PyValueError::new_err("set_num_threads: n must be >= 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| PyValueError::new_err(format!("set_num_threads: {e}")))?;
    *POOL.lock().unwrap() = Some(Arc::new(pool));
    Ok(())
}

/// The number of worker threads currently used.
#[pyfunction]
pub fn get_num_threads() -> usize {
    match POOL.lock().unwrap().as_ref() {
        Some(p) => p.current_num_threads(),
        None => rayon::current_num_threads(),
    }
}

/// The IIF force law F(R) (paper eq. 16) evaluated at R = r/h.
#[pyfunction]
pub fn iif_force_law(r_over_h: f64) -> f64 {
    crate::physics::surface_tension::force_law(r_over_h)
}

/// The stored IIF calibration table: list of (kernel, dim, h/dx, kappa,
/// measured Laplace slope / sigma at kappa = 1).
#[pyfunction]
pub fn iif_calibration() -> Vec<(&'static str, usize, f64, f64, f64)> {
    crate::physics::surface_tension::iif::CALIBRATION.iter().map(|&(k, d, r, c, m)| (k.name(), d, r, c, m)).collect()
}
