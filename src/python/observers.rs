//! The recorders' bindings: `Engine.add_recorder`, `Engine.observe` and
//! the recorded series, with their argument checks, for either dimension.

use super::convert::scene_err;
use super::engine::{with_sim, Engine};
use crate::observe::measures::{Field, ProbeSet};
use crate::observe::{Measure, Observed, Recorder, Schedule, Series};
use crate::particles::Vector;
use numpy::PyArray1;
use pyo3::prelude::*;

/// The optional arguments of `Engine.observe`; which are used depends on
/// the measure.
pub struct MeasureArgs<'a> {
    pub point: Option<Vec<f64>>,
    pub field: &'a str,
    pub set: &'a str,
    pub min_support: f64,
    pub id: Option<u64>,
    pub wall_surface: f64,
    pub band: f64,
    pub max_gap: f64,
    pub centre: f64,
    pub dx: Option<f64>,
    pub diameter: Option<f64>,
}

fn positive(name: &str, v: Option<f64>) -> PyResult<f64> {
    match v {
        Some(x) if x > 0.0 && x.is_finite() => Ok(x),
        Some(x) => Err(scene_err(name, format!("must be a positive length in m, got {x}"))),
        None => Err(scene_err(name, "is required for this measure")),
    }
}

fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(scene_err(name, format!("must be finite, got {v}")))
    }
}

fn field(name: &str) -> PyResult<Field> {
    Field::parse(name).ok_or_else(|| scene_err("quantity", format!("must be 'pressure' or 'density', got '{name}'")))
}

fn measure<const D: usize>(kind: &str, a: &MeasureArgs<'_>) -> PyResult<Measure<D>> {
    Ok(match kind {
        "point" => {
            let p = a.point.as_ref().ok_or_else(|| scene_err("point", "is required for a point probe"))?;
            if p.len() != D || p.iter().any(|c| !c.is_finite()) {
                return Err(scene_err("point", format!("must be {D} finite coordinates, got {p:?}")));
            }
            let set = ProbeSet::parse(a.set)
                .ok_or_else(|| scene_err("particles", format!("must be 'fluid', 'wall' or 'all', got '{}'", a.set)))?;
            let min_support = finite("min_support", a.min_support)?;
            Measure::Point { point: Vector::<D>::from_column_slice(p), field: field(a.field)?, set, min_support }
        }
        "particle" => Measure::Particle {
            id: a.id.ok_or_else(|| scene_err("id", "is required for a particle measure"))?,
            field: field(a.field)?,
            index: 0,
        },
        "spread" => Measure::Spread {
            wall_surface: finite("wall_surface", a.wall_surface)?,
            band: positive("band", Some(a.band))?,
            max_gap: positive("max_gap", Some(a.max_gap))?,
            centre: finite("centre", a.centre)?,
            dx: positive("dx", a.dx)?,
            diameter: positive("diameter", a.diameter)?,
        },
        "lowest" => {
            Measure::Lowest { wall_surface: finite("wall_surface", a.wall_surface)?, dx: positive("dx", a.dx)? }
        }
        "finite" => Measure::Finite,
        _ => {
            return Err(scene_err(
                "measure",
                format!("unknown measure '{kind}'; use 'point', 'particle', 'spread', 'lowest' or 'finite'"),
            ))
        }
    })
}

pub fn add_recorder<const D: usize>(
    s: &mut Observed<D>,
    name: &str,
    start: f64,
    interval: f64,
    until: Option<f64>,
) -> PyResult<()> {
    if s.observers.recorder(name).is_some() {
        return Err(scene_err("recorder", format!("'{name}' exists already")));
    }
    finite("start", start)?;
    if !(interval > 0.0 && interval.is_finite()) {
        return Err(scene_err("interval", format!("must be a positive time in s, got {interval}")));
    }
    if let Some(u) = until {
        finite("until", u)?;
    }
    s.observers.recorders.push(Recorder {
        name: name.to_owned(),
        schedule: Schedule::new(start, interval, until),
        series: Vec::new(),
    });
    Ok(())
}

pub fn observe<const D: usize>(
    s: &mut Observed<D>,
    recorder: &str,
    name: &str,
    kind: &str,
    args: &MeasureArgs<'_>,
) -> PyResult<()> {
    let m = measure::<D>(kind, args)?;
    let r = recorder_mut(s, recorder)?;
    if r.series.iter().any(|x| x.name == name) {
        return Err(scene_err("name", format!("recorder '{recorder}' has a measure '{name}' already")));
    }
    r.series.push(Series { name: name.to_owned(), measure: m, times: Vec::new(), values: Vec::new() });
    Ok(())
}

fn recorder_mut<'a, const D: usize>(s: &'a mut Observed<D>, name: &str) -> PyResult<&'a mut Recorder<D>> {
    s.observers.recorder_mut(name).ok_or_else(|| scene_err("recorder", format!("no recorder named '{name}'")))
}

pub fn find_recorder<'a, const D: usize>(s: &'a Observed<D>, name: &str) -> PyResult<&'a Recorder<D>> {
    s.observers.recorder(name).ok_or_else(|| scene_err("recorder", format!("no recorder named '{name}'")))
}

/// Put back saved series (a checkpoint restart): the clock's next tick and,
/// per measure by name, its times and values.
pub fn restore<const D: usize>(
    s: &mut Observed<D>,
    name: &str,
    next: u64,
    series: Vec<(String, Vec<f64>, Vec<f64>)>,
) -> PyResult<()> {
    let r = recorder_mut(s, name)?;
    for (m, t, v) in series {
        if t.len() != v.len() {
            return Err(scene_err("series", format!("'{m}': {} times but {} values", t.len(), v.len())));
        }
        let x = r
            .series
            .iter_mut()
            .find(|x| x.name == m)
            .ok_or_else(|| scene_err("series", format!("recorder '{name}' has no measure '{m}'")))?;
        x.times = t;
        x.values = v;
    }
    r.schedule.next = next;
    Ok(())
}

/// Recorders: clocks and measures the core samples while it steps.
#[pymethods]
impl Engine {
    /// A recorder: a clock ticking at start + k interval (s) up to `until`;
    /// its measures are sampled at the first step on or after each tick.
    #[pyo3(signature = (name, start, interval, until=None))]
    fn add_recorder(&mut self, name: &str, start: f64, interval: f64, until: Option<f64>) -> PyResult<()> {
        with_sim!(&mut self.inner, s => add_recorder(s, name, start, interval, until))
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
        with_sim!(&mut self.inner, s => observe(s, recorder, name, measure, &args))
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
            let r = find_recorder(s, recorder)?;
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
        with_sim!(&mut self.inner, s => restore(s, recorder, next, series))
    }

    /// (seconds, samples) spent in the recorders.
    fn observer_timing(&self) -> (f64, u64) {
        with_sim!(&self.inner, s => (s.observers.seconds, s.observers.samples))
    }
}
