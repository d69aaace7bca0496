//! Zero-copy numpy views of the engine's buffers.
//!
//! A view borrows the buffer in place and keeps the engine object alive
//! through its base object; it is read-only, since the state changes only
//! through the engine's methods.

use super::engine::{view, with_sim, Engine};
use crate::particles::Vector;
use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::npyffi::flags::NPY_ARRAY_WRITEABLE;
use numpy::{Element, PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A buffer of scalars, lent as an array of shape (len,).
pub struct Scalars<T> {
    ptr: *const T,
    len: usize,
}

/// A buffer of D-vectors, lent as an array of shape (len, D).
pub struct Vectors {
    ptr: *const f64,
    len: usize,
    cols: usize,
}

/// A buffer the engine owns, located by pointer and shape.
pub trait Buffer {
    type Raw: Lend;
    fn raw(&self) -> Self::Raw;
}

/// What a located buffer becomes in numpy.
pub trait Lend {
    type Array;
    fn len(&self) -> usize;
    /// The read-only view, owned by `owner`.
    fn lend<'py>(self, owner: &Bound<'py, Engine>) -> Bound<'py, Self::Array>;
}

macro_rules! scalar_buffer {
    ($($t:ty),*) => {$(
        impl Buffer for [$t] {
            type Raw = Scalars<$t>;
            fn raw(&self) -> Scalars<$t> {
                Scalars { ptr: self.as_ptr(), len: self.len() }
            }
        }
    )*};
}
scalar_buffer!(f64, u8, u64);

impl<const D: usize> Buffer for [Vector<D>] {
    type Raw = Vectors;
    fn raw(&self) -> Vectors {
        // a Vector<D> is D contiguous f64 (nalgebra's column storage)
        Vectors { ptr: self.as_ptr() as *const f64, len: self.len(), cols: if self.is_empty() { 0 } else { D } }
    }
}

impl<T: Element> Lend for Scalars<T> {
    type Array = PyArray1<T>;
    fn len(&self) -> usize {
        self.len
    }
    fn lend<'py>(self, owner: &Bound<'py, Engine>) -> Bound<'py, PyArray1<T>> {
        // SAFETY: the buffer belongs to the engine and never moves: the
        // particle arrays are boxed slices that only `Particles` could
        // replace (it never does), the other fields are sized once at
        // construction; and the array keeps the engine alive through its
        // base object, so the pointer stays valid as long as the view.
        let view = unsafe { ArrayView1::from_shape_ptr(self.len, self.ptr) };
        let arr = unsafe { PyArray1::borrow_from_array(&view, owner.clone().into_any()) };
        // SAFETY: clearing the WRITEABLE flag of an array we just created.
        unsafe { (*arr.as_array_ptr()).fields.flags &= !NPY_ARRAY_WRITEABLE };
        arr
    }
}

impl Lend for Vectors {
    type Array = PyArray2<f64>;
    fn len(&self) -> usize {
        self.len
    }
    fn lend<'py>(self, owner: &Bound<'py, Engine>) -> Bound<'py, PyArray2<f64>> {
        // SAFETY: as for `Scalars`; the rows are the vectors' contiguous f64.
        let view = unsafe { ArrayView2::from_shape_ptr((self.len, self.cols), self.ptr) };
        let arr = unsafe { PyArray2::borrow_from_array(&view, owner.clone().into_any()) };
        // SAFETY: clearing the WRITEABLE flag of an array we just created.
        unsafe { (*arr.as_array_ptr()).fields.flags &= !NPY_ARRAY_WRITEABLE };
        arr
    }
}

/// The particle arrays and the fields of optional effects, as read-only
/// zero-copy numpy views.
#[pymethods]
impl Engine {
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
}
