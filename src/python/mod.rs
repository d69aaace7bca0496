//! Python bindings (`dropsph._core`): the only place pyo3 and numpy appear.
//!
//! A thin layer: it converts arrays and option dictionaries into a
//! [`SceneConfig`], dispatches once on the dimension, lends the particle
//! buffers to numpy as read-only views owned by the engine object, and maps
//! each [`SimError`] variant onto its own Python exception class.

mod checkpoint;
mod convert;
mod diagnostics;
mod engine;
mod functions;
mod observers;
mod views;

use pyo3::prelude::*;

pyo3::create_exception!(
    _core,
    SceneError,
    pyo3::exceptions::PyValueError,
    "Bad scene or physics input, raised before any step runs."
);
pyo3::create_exception!(
    _core,
    DivergenceError,
    pyo3::exceptions::PyRuntimeError,
    "A run produced non-finite values; the arrays hold the last good state."
);
pyo3::create_exception!(
    _core,
    StabilityError,
    pyo3::exceptions::PyRuntimeError,
    "A stability guard fired (penetration, compression, pair distance, dt collapse)."
);

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("DivergenceError", py.get_type::<DivergenceError>())?;
    m.add("StabilityError", py.get_type::<StabilityError>())?;
    m.add_class::<engine::Engine>()?;
    m.add_function(wrap_pyfunction!(functions::set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(functions::get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(functions::iif_force_law, m)?)?;
    m.add_function(wrap_pyfunction!(functions::iif_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(convert::physics_options, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
