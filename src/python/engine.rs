//! The `Engine` class: one simulation of either dimension.

use super::convert::{scene_err, to_pyerr, vectors};
use super::functions::{in_pool, internal};
use super::observers::{self, MeasureArgs};
use super::views::{Buffer, Lend};
use crate::numerics::kernel::KernelKind;
use crate::observe::Observed;
use crate::step::simulation::Simulation;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The simulation with its observers (it dereferences to the simulation).
enum Inner {
    D2(Box<Observed<2>>),
    D3(Box<Observed<3>>),
}

macro_rules! with_sim {
    ($inner:expr, $s:ident => $body:expr) => {
        match $inner {
            Inner::D2($s) => $body,
            Inner::D3($s) => $body,
        }
    };
}

/// A numpy view of one of the simulation's buffers (`$s` binds the
/// simulation of either dimension); `optional`: None when the buffer is
/// empty (the effect that fills it is off).
macro_rules! view {
    ($slf:expr, $s:ident => $buffer:expr) => {{
        let raw = with_sim!(&$slf.borrow().inner, $s => Buffer::raw(&$buffer[..]));
        raw.lend($slf)
    }};
    (optional $slf:expr, $s:ident => $buffer:expr) => {{
        let raw = with_sim!(&$slf.borrow().inner, $s => Buffer::raw(&$buffer[..]));
        (raw.len() > 0).then(|| raw.lend($slf))
    }};
}

/// The simulation engine (use `dropsph.Simulation`, which wraps it).
#[pyclass(module = "dropsph._core")]
pub struct Engine {
    inner: Inner,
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
    fn dim(&self) -> usize {
        match self.inner {
            Inner::D2(_) => 2,
            Inner::D3(_) => 3,
        }
    }
    #[getter]
    fn n_particles(&self) -> usize {
        with_sim!(&self.inner, s => s.ctx.particles.len())
    }
    #[getter]
    fn n_fluid(&self) -> usize {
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

    #[getter]
    fn positions<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        view!(slf, s => s.ctx.particles.positions())
    }
    #[getter]
    fn velocities<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        view!(slf, s => s.ctx.particles.velocities())
    }
    #[getter]
    fn densities<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        view!(slf, s => s.ctx.particles.densities())
    }
    #[getter]
    fn pressures<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        view!(slf, s => s.ctx.particles.pressures())
    }
    /// Virial pressure of the pairwise surface-tension model (fluid only);
    /// None unless one is on.
    #[getter]
    fn virial_pressures<'py>(slf: &Bound<'py, Self>) -> Option<Bound<'py, PyArray1<f64>>> {
        view!(optional slf, s => s.ctx.virial_pressure)
    }
    /// CSF curvature kappa_i = div n^ in 1/m (fluid only); None unless CSF is on.
    #[getter]
    fn curvatures<'py>(slf: &Bound<'py, Self>) -> Option<Bound<'py, PyArray1<f64>>> {
        view!(optional slf, s => s.ctx.surface.curvature())
    }
    /// CSF colour-gradient normals n_i in 1/m (fluid only, pointing out of
    /// the liquid); None unless CSF is on.
    #[getter]
    fn surface_normals<'py>(slf: &Bound<'py, Self>) -> Option<Bound<'py, PyArray2<f64>>> {
        view!(optional slf, s => s.ctx.surface.normal())
    }
    #[getter]
    fn masses<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        view!(slf, s => s.ctx.particles.masses())
    }
    #[getter]
    fn kinds<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<u8>> {
        view!(slf, s => s.ctx.particles.kinds())
    }
    #[getter]
    fn ids<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<u64>> {
        view!(slf, s => s.ctx.particles.ids())
    }
    /// Specific internal energy view, or None when the energy equation is off.
    #[getter]
    fn energies<'py>(slf: &Bound<'py, Self>) -> Option<Bound<'py, PyArray1<f64>>> {
        view!(optional slf, s => s.ctx.particles.energies())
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

    /// A recorder: a clock ticking at start + k interval (s) up to `until`;
    /// its measures are sampled at the first step on or after each tick.
    #[pyo3(signature = (name, start, interval, until=None))]
    fn add_recorder(&mut self, name: &str, start: f64, interval: f64, until: Option<f64>) -> PyResult<()> {
        with_sim!(&mut self.inner, s => observers::add_recorder(s, name, start, interval, until))
    }

    /// Add a measure to a recorder: "point" (Shepard probe), "particle"
    /// (by id), "spread" (D*), "lowest" (fluid height above the wall in
    /// dx) or "finite". Its first sample is taken at the next due tick,
    /// which can be now (before the next step).
    #[pyo3(signature = (recorder, name, measure, *, point=None, quantity="pressure", particles="fluid",
                        min_support=0.25, id=None, wall_surface=0.0, band=1.5, max_gap=2.0, centre=0.0,
                        dx=None, diameter=None))]
    #[allow(clippy::too_many_arguments)]
    fn observe(
        &mut self,
        recorder: &str,
        name: &str,
        measure: &str,
        point: Option<Vec<f64>>,
        quantity: &str,
        particles: &str,
        min_support: f64,
        id: Option<u64>,
        wall_surface: f64,
        band: f64,
        max_gap: f64,
        centre: f64,
        dx: Option<f64>,
        diameter: Option<f64>,
    ) -> PyResult<()> {
        let args = MeasureArgs {
            point,
            field: quantity,
            set: particles,
            min_support,
            id,
            wall_surface,
            band,
            max_gap,
            centre,
            dx,
            diameter,
        };
        with_sim!(&mut self.inner, s => observers::observe(s, recorder, name, measure, &args))
    }

    /// Sample the recorders that are due now, without stepping.
    fn sample_due(&mut self) {
        with_sim!(&mut self.inner, s => s.sample_due())
    }

    /// Names of the recorders, in the order they were added.
    fn recorders(&self) -> Vec<String> {
        with_sim!(&self.inner, s => s.observers.recorders.iter().map(|r| r.name.clone()).collect())
    }

    /// A recorder's clock (start, interval, until, next tick) and its
    /// series [(name, times, values), ...].
    #[allow(clippy::type_complexity)]
    fn recorded<'py>(
        &self,
        py: Python<'py>,
        recorder: &str,
    ) -> PyResult<((f64, f64, Option<f64>, u64), Vec<(String, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)>)>
    {
        with_sim!(&self.inner, s => {
            let r = observers::recorder(s, recorder)?;
            let c = &r.schedule;
            Ok((
                (c.start, c.interval, c.until, c.next),
                r.series
                    .iter()
                    .map(|x| (x.name.clone(), PyArray1::from_slice(py, &x.times), PyArray1::from_slice(py, &x.values)))
                    .collect(),
            ))
        })
    }

    /// Put back a recorder's next tick and series (checkpoint restarts).
    fn restore_recorded(
        &mut self,
        recorder: &str,
        next: u64,
        series: Vec<(String, Vec<f64>, Vec<f64>)>,
    ) -> PyResult<()> {
        with_sim!(&mut self.inner, s => observers::restore(s, recorder, next, series))
    }

    /// (seconds, samples) spent in the recorders.
    fn observer_timing(&self) -> (f64, u64) {
        with_sim!(&self.inner, s => (s.observers.seconds, s.observers.samples))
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

    /// Internal: (dt0_acoustic, counters) for checkpoints.
    fn checkpoint_extras(&self) -> (f64, Vec<u64>) {
        with_sim!(&self.inner, s => (s.dt0_acoustic, s.ctx.counters.snapshot().to_vec()))
    }

    /// Internal: the guard limits, by the names of `set_guard_limits`
    /// (checkpoints).
    fn guard_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        with_sim!(&self.inner, s => super::diagnostics::guard_limits(py, &s.guard_limits))
    }

    /// Internal: (adaptive dt, recovery cap or None, step retries, retried
    /// steps) for checkpoints.
    fn retry_state(&self) -> (f64, Option<f64>, u64, u64) {
        with_sim!(&self.inner, s => (s.dt, s.dt_cap.is_finite().then_some(s.dt_cap), s.step_retries, s.retried_steps))
    }

    /// Internal: restore `retry_state` from a checkpoint (after `restore_state`).
    fn restore_retry_state(
        &mut self,
        dt: f64,
        dt_cap: Option<f64>,
        step_retries: u64,
        retried_steps: u64,
    ) -> PyResult<()> {
        let cap = dt_cap.unwrap_or(f64::INFINITY);
        if !(dt.is_finite() && dt > 0.0 && cap > 0.0) {
            return Err(scene_err("checkpoint", format!("bad retry state: dt {dt}, cap {cap}")));
        }
        with_sim!(&mut self.inner, s => s.restore_retry_state(dt, cap, step_retries, retried_steps));
        Ok(())
    }

    /// Internal: (acc, drho, de, xsph, valid) cached rates (checkpoints).
    #[allow(clippy::type_complexity)]
    fn cached_rates(&self) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>, Vec<Vec<f64>>, bool) {
        with_sim!(&self.inner, s => {
            let r = &s.ctx.rates;
            (
                r.acc.iter().map(|v| v.iter().copied().collect()).collect(),
                r.drho.clone(),
                r.de.clone(),
                r.xsph.iter().map(|v| v.iter().copied().collect()).collect(),
                s.rates_valid,
            )
        })
    }

    /// Internal: restore cached rates from a checkpoint.
    fn restore_rates(
        &mut self,
        acc: PyReadonlyArray2<'_, f64>,
        drho: PyReadonlyArray1<'_, f64>,
        de: PyReadonlyArray1<'_, f64>,
        xsph: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let nf = self.n_fluid();
        let dim = self.dim();
        if acc.shape() != [nf, dim] || drho.len() != nf {
            return Err(scene_err("checkpoint", "cached rates do not match the scene"));
        }
        let (dr, e) = (drho.as_array().to_vec(), de.as_array().to_vec());
        with_sim!(&mut self.inner, s => super::checkpoint::restore_rates(s, &acc, &dr, &e, &xsph))
    }

    /// Internal: positions at the last neighbour-list build (checkpoints).
    fn neighbour_reference<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = with_sim!(&self.inner, s => s.ctx.neighbours.reference().iter().map(|v| v.iter().copied().collect()).collect());
        PyArray2::from_vec2(py, &rows).unwrap_or_else(|_| PyArray2::zeros(py, [0, self.dim()], false))
    }

    /// Internal: rebuild the neighbour lists from checkpointed reference positions.
    fn restore_neighbour_reference(&mut self, reference: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let n = self.n_particles();
        if reference.shape() != [n, self.dim()] {
            return Err(scene_err("checkpoint", "neighbour reference positions do not match the scene"));
        }
        match &mut self.inner {
            Inner::D2(s) => s.restore_neighbour_reference(&vectors::<2>("reference", &reference)?),
            Inner::D3(s) => s.restore_neighbour_reference(&vectors::<3>("reference", &reference)?),
        }
        Ok(())
    }

    /// Internal: overwrite the dynamic state from a checkpoint.
    #[allow(clippy::too_many_arguments)]
    fn restore_state(
        &mut self,
        positions: PyReadonlyArray2<'_, f64>,
        velocities: PyReadonlyArray2<'_, f64>,
        densities: PyReadonlyArray1<'_, f64>,
        pressures: PyReadonlyArray1<'_, f64>,
        energies: PyReadonlyArray1<'_, f64>,
        time: f64,
        steps: u64,
        dt: f64,
        dt0_acoustic: f64,
        counters: Vec<u64>,
    ) -> PyResult<()> {
        let n = self.n_particles();
        let dim = self.dim();
        if positions.shape() != [n, dim] || velocities.shape() != [n, dim] {
            return Err(scene_err(
                "checkpoint",
                format!("particle arrays do not match the scene ({n} particles, {dim}D)"),
            ));
        }
        if densities.len() != n || pressures.len() != n || counters.len() != 4 {
            return Err(scene_err("checkpoint", "scalar arrays do not match the scene"));
        }
        let c = [counters[0], counters[1], counters[2], counters[3]];
        let (rho, p, e) = (densities.as_array().to_vec(), pressures.as_array().to_vec(), energies.as_array().to_vec());
        let state = super::checkpoint::State { rho: &rho, p: &p, e: &e, time, steps, dt, dt0_acoustic, counters: c };
        with_sim!(&mut self.inner, s => super::checkpoint::restore_state(s, &positions, &velocities, state))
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
