//! The `Engine` class: one simulation of either dimension.

use super::convert::{scene_err, to_pyerr, vectors};
use super::functions::{in_pool, internal};
use crate::numerics::kernel::KernelKind;
use crate::observe::Observed;
use crate::step::simulation::Simulation;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The simulation with its observers (it dereferences to the simulation).
pub(super) enum Inner {
    D2(Box<Observed<2>>),
    D3(Box<Observed<3>>),
}

macro_rules! with_sim {
    ($inner:expr, $s:ident => $body:expr) => {
        match $inner {
            $crate::python::engine::Inner::D2($s) => $body,
            $crate::python::engine::Inner::D3($s) => $body,
        }
    };
}

pub(super) use with_sim;

/// A numpy view of one of the simulation's buffers (`$s` binds the
/// simulation of either dimension); `optional`: None when the buffer is
/// empty (the effect that fills it is off).
macro_rules! view {
    ($slf:expr, $s:ident => $buffer:expr) => {{
        let raw = with_sim!(&$slf.borrow().inner, $s => $crate::python::views::Buffer::raw(&$buffer[..]));
        $crate::python::views::Lend::lend(raw, $slf)
    }};
    (optional $slf:expr, $s:ident => $buffer:expr) => {{
        let raw = with_sim!(&$slf.borrow().inner, $s => $crate::python::views::Buffer::raw(&$buffer[..]));
        (raw.len() > 0).then(|| $crate::python::views::Lend::lend(raw, $slf))
    }};
}

pub(super) use view;

/// The simulation engine (use `dropsph.Simulation`, which wraps it).
#[pyclass(module = "dropsph._core")]
pub struct Engine {
    pub(super) inner: Inner,
}

#[pymethods]
impl Engine {
    #[new]
    #[pyo3(signature = (*, dim, dx, smoothing_ratio, kernel, rest_density, fluid_positions, fluid_velocities,
                        fluid_densities, fluid_masses, wall_positions, physics, domain=None, periodic=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        dim: usize,
        dx: f64,
        smoothing_ratio: f64,
        kernel: &str,
        rest_density: f64,
        fluid_positions: PyReadonlyArray2<'_, f64>,
        fluid_velocities: PyReadonlyArray2<'_, f64>,
        fluid_densities: PyReadonlyArray1<'_, f64>,
        fluid_masses: PyReadonlyArray1<'_, f64>,
        wall_positions: PyReadonlyArray2<'_, f64>,
        physics: &Bound<'_, PyDict>,
        domain: Option<(Vec<f64>, Vec<f64>)>,
        periodic: Option<Vec<bool>>,
    ) -> PyResult<Self> {
        let kind = KernelKind::parse(kernel)
            .ok_or_else(|| scene_err("kernel", format!("unknown kernel '{kernel}'; use 'cubic' or 'wendland'")))?;
        let phys = super::convert::physics(physics)?;
        let periodic = periodic.unwrap_or_else(|| vec![false; dim]);
        // one scene builder, dispatched once on the dimension
        macro_rules! make {
            ($d:literal, $variant:ident) => {{
                let sc = super::convert::scene::<$d>(
                    dx,
                    smoothing_ratio,
                    kind,
                    rest_density,
                    &fluid_positions,
                    &fluid_velocities,
                    &fluid_densities,
                    &fluid_masses,
                    &wall_positions,
                    domain,
                    periodic,
                    phys,
                )?;
                Inner::$variant(Box::new(Observed::new(
                    py.detach(|| in_pool(|| Simulation::new(sc))).map_err(internal)?.map_err(|e| to_pyerr(py, e))?,
                )))
            }};
        }
        let inner = match dim {
            2 => make!(2, D2),
            3 => make!(3, D3),
            _ => return Err(scene_err("dim", format!("must be 2 or 3, got {dim}"))),
        };
        Ok(Self { inner })
    }

    /// Advance n steps, releasing the GIL; Ctrl-C is honoured between
    /// steps. The recorders sample after every step.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        for _ in 0..n {
            let r = py.detach(|| in_pool(|| with_sim!(&mut self.inner, s => s.step())));
            r.map_err(internal)?.map_err(|e| to_pyerr(py, e))?;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Step until time >= t_end or max_steps steps; returns steps taken.
    /// No step passes `until` (default t_end with `land`, else none): the
    /// one that would ends on it. So with `land` the run ends on t_end, and
    /// without it stops at the first step on or after t_end. The recorders
    /// sample after every step; Ctrl-C is honoured every few steps.
    #[pyo3(signature = (t_end, max_steps=u64::MAX, land=true, until=None))]
    fn run_until(
        &mut self,
        py: Python<'_>,
        t_end: f64,
        max_steps: u64,
        land: bool,
        until: Option<f64>,
    ) -> PyResult<u64> {
        let limit = until.or(land.then_some(t_end));
        if !t_end.is_finite() {
            return Err(scene_err("t_end", "must be finite"));
        }
        let mut done = 0;
        while done < max_steps {
            let chunk = (max_steps - done).min(16);
            let n = py
                .detach(|| in_pool(|| with_sim!(&mut self.inner, s => s.run(t_end, chunk, limit))))
                .map_err(internal)?
                .map_err(|e| to_pyerr(py, e))?;
            done += n;
            py.check_signals()?;
            if n < chunk {
                break;
            }
        }
        Ok(done)
    }

    #[getter]
    fn time(&self) -> f64 {
        with_sim!(&self.inner, s => s.time())
    }
    #[getter]
    fn dt(&self) -> f64 {
        with_sim!(&self.inner, s => s.next_dt())
    }
    #[getter]
    fn dt_criterion(&self) -> &'static str {
        with_sim!(&self.inner, s => s.last_step.criterion.name())
    }
    #[getter]
    fn steps(&self) -> u64 {
        with_sim!(&self.inner, s => s.steps())
    }
    #[getter]
    pub(super) fn dim(&self) -> usize {
        match self.inner {
            Inner::D2(_) => 2,
            Inner::D3(_) => 3,
        }
    }
    #[getter]
    pub(super) fn n_particles(&self) -> usize {
        with_sim!(&self.inner, s => s.ctx.particles.len())
    }
    #[getter]
    pub(super) fn n_fluid(&self) -> usize {
        with_sim!(&self.inner, s => s.ctx.particles.n_fluid())
    }
    #[getter]
    fn sound_speed(&self) -> f64 {
        with_sim!(&self.inner, s => s.ctx.eos.sound_speed)
    }
    #[getter]
    fn smoothing_length(&self) -> f64 {
        with_sim!(&self.inner, s => s.ctx.kernel.h)
    }
    /// (s_ff, s_fw): the IIF pair strengths chosen from sigma and the angle.
    #[getter]
    fn iif_strengths(&self) -> (f64, f64) {
        with_sim!(&self.inner, s => (s.ctx.params.s_ff, s.ctx.params.s_fw))
    }

    /// Replace the fluid velocities (shape (n_fluid, dim), finite).
    fn set_velocities(&mut self, v: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let nf = self.n_fluid();
        let shape = v.shape().to_vec();
        let dim = self.dim();
        if shape != [nf, dim] {
            return Err(scene_err("velocities", format!("must have shape ({nf}, {dim}), got {shape:?}")));
        }
        let a = v.as_array();
        if let Some(i) = a.rows().into_iter().position(|r| !r.iter().all(|c| c.is_finite())) {
            return Err(scene_err("velocities", format!("row {i} is not finite")));
        }
        match &mut self.inner {
            Inner::D2(s) => s.set_fluid_velocities(&vectors::<2>("velocities", &v)?),
            Inner::D3(s) => s.set_fluid_velocities(&vectors::<3>("velocities", &v)?),
        }
        Ok(())
    }

    /// Extrapolate only the wall particles within reach of the fluid (on,
    /// the default) or every wall particle (off: the reference the tests
    /// compare the active set with).
    fn set_active_wall_set(&mut self, on: bool) {
        with_sim!(&mut self.inner, s => s.set_active_wall_set(on))
    }

    /// {pass_name: (seconds, calls)}
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_sim!(&self.inner, s => {
            for (name, t) in s.pipeline.timings() {
                d.set_item(*name, (t.seconds, t.calls))?;
            }
        });
        Ok(d)
    }

    fn reset_timings(&mut self) {
        with_sim!(&mut self.inner, s => {
            s.pipeline.reset_timings();
            s.observers.seconds = 0.0;
            s.observers.samples = 0;
        })
    }

    /// [(pass_name, [effects...]), ...] in execution order.
    fn passes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let v: Vec<(&str, Vec<&str>)> = with_sim!(&self.inner, s => s.pipeline.describe());
        PyList::new(py, v)
    }

    /// Counters and current diagnostics.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        with_sim!(&self.inner, s => super::diagnostics::diagnostics(py, s))
    }

    /// Guard warnings since the last call: [(hazard, step, message)].
    fn take_warnings(&mut self) -> Vec<(&'static str, u64, String)> {
        with_sim!(&mut self.inner, s => s.warnings.drain(..).map(|w| (w.hazard, w.step, w.message)).collect())
    }

    /// Guard thresholds: penetration (dx), compression warn/error
    /// (fraction of rho0), pair distance warn/error (dx), and the number of
    /// halved-dt retries of a failed step.
    #[pyo3(signature = (penetration=None, compression_warn=None, compression_error=None, pair_distance_warn=None, pair_distance_error=None, max_retries=None))]
    #[allow(clippy::too_many_arguments)]
    fn set_guard_limits(
        &mut self,
        penetration: Option<f64>,
        compression_warn: Option<f64>,
        compression_error: Option<f64>,
        pair_distance_warn: Option<f64>,
        pair_distance_error: Option<f64>,
        max_retries: Option<i64>,
    ) -> PyResult<()> {
        super::diagnostics::check_guard_limits(
            [penetration, compression_warn, compression_error, pair_distance_warn, pair_distance_error],
            max_retries,
        )?;
        with_sim!(&mut self.inner, s => {
            let l = &mut s.guard_limits;
            if let Some(v) = penetration { l.penetration = v; }
            if let Some(v) = compression_warn { l.compression_warn = v; }
            if let Some(v) = compression_error { l.compression_error = v; }
            if let Some(v) = pair_distance_warn { l.pair_distance_warn = v; }
            if let Some(v) = pair_distance_error { l.pair_distance_error = v; }
            if let Some(n) = max_retries { l.max_retries = n as u32; }
        });
        Ok(())
    }

    fn kinetic_energy(&self) -> f64 {
        with_sim!(&self.inner, s => s.kinetic_energy())
    }
    fn total_energy(&self) -> f64 {
        with_sim!(&self.inner, s => s.total_energy())
    }
    fn surface_energy(&self) -> f64 {
        with_sim!(&self.inner, s => s.surface_energy())
    }
}
