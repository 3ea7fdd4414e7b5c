//! The `Mesh` class: loading, cleaning and querying a triangle mesh.

use std::path::Path;
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use graspy_core::mesh::{LoadOptions, Mesh, Units};

use crate::convert::rows3;
use crate::errors::{detached, to_py_err, to_python, InputError, MeshError};

fn parse_units(units: Option<&str>) -> PyResult<Option<Units>> {
    units.map(Units::parse).transpose().map_err(to_py_err)
}

/// A cleaned, consistently oriented triangle mesh in metres.
#[pyclass(name = "Mesh", module = "graspy._core", frozen)]
pub struct PyMesh {
    pub inner: Arc<Mesh>,
    pub units: Option<Units>,
}

#[pymethods]
impl PyMesh {
    /// Reads and cleans a mesh file (.obj, .stl, .ply).
    #[staticmethod]
    #[pyo3(signature = (path, units=None, weld_tolerance=None))]
    fn load(py: Python<'_>, path: &str, units: Option<&str>, weld_tolerance: Option<f64>) -> PyResult<Self> {
        let units = parse_units(units)?;
        let limits = graspy_core::mesh::io::Limits::from_env().map_err(to_py_err)?;
        let mut options = LoadOptions { units, limits, ..Default::default() };
        if let Some(t) = weld_tolerance {
            options.relative_weld_tolerance = t;
        }
        let path = path.to_string();
        let mesh = detached(py, move || Mesh::load(Path::new(&path), &options))?;
        Ok(PyMesh { inner: Arc::new(mesh), units })
    }

    /// Cleans vertex (n, 3) and face (m, 3) arrays.
    #[staticmethod]
    #[pyo3(signature = (vertices, faces, name="<arrays>", units=None, weld_tolerance=None))]
    fn from_arrays(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        faces: PyReadonlyArray2<'_, i64>,
        name: &str,
        units: Option<&str>,
        weld_tolerance: Option<f64>,
    ) -> PyResult<Self> {
        let units = parse_units(units)?;
        let v = vertices.as_array();
        let f = faces.as_array();
        if v.ncols() != 3 || f.ncols() != 3 {
            return Err(InputError::new_err(format!("vertices must be (n, 3) and faces (m, 3); got {:?} and {:?}", v.shape(), f.shape())));
        }
        if let Some(bad) = f.iter().find(|&&i| i < 0 || i > u32::MAX as i64) {
            return Err(MeshError::new_err(format!("{name}: face index {bad} is out of range")));
        }
        let positions = v.rows().into_iter().map(|r| parry_vector(r[0], r[1], r[2])).collect();
        let triangles = f.rows().into_iter().map(|r| [r[0] as u32, r[1] as u32, r[2] as u32]).collect();
        let limits = graspy_core::mesh::io::Limits::from_env().map_err(to_py_err)?;
        let mut options = LoadOptions { units, limits, ..Default::default() };
        if let Some(t) = weld_tolerance {
            options.relative_weld_tolerance = t;
        }
        let name = name.to_string();
        let mesh = detached(py, move || Mesh::from_arrays(&name, positions, triangles, &options))?;
        Ok(PyMesh { inner: Arc::new(mesh), units })
    }

    /// Vertex positions, (n, 3) float64, metres.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.vertices().iter().flat_map(|p| p.to_array()).collect();
        Array2::from_shape_vec((flat.len() / 3, 3), flat).expect("shape").into_pyarray(py)
    }

    /// Triangles as vertex indices, (m, 3) uint32, wound counter-clockwise seen from outside.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        let flat: Vec<u32> = self.inner.triangles().iter().flatten().copied().collect();
        Array2::from_shape_vec((flat.len() / 3, 3), flat).expect("shape").into_pyarray(py)
    }

    /// One label per face, (m,) uint32: the OBJ group or object and material the face came
    /// from, numbered from 0 in order of first appearance; all 0 for STL, PLY and arrays.
    #[getter]
    fn face_labels<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<u32>> {
        numpy::PyArray1::from_slice(py, self.inner.face_labels())
    }

    /// Where the mesh came from.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.display().to_string()
    }

    /// The cleaning report, as a dict.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.report)
    }

    /// Warnings: a list of {code, message} dicts.
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.warnings)
    }

    /// Closest surface point to each row of `points` (n, 3), as a dict: `points` (n, 3),
    /// `normals` (inward, (n, 3)), `distances` (n,).
    fn closest_points<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let query = rows3("points", &points)?;
        let inner = self.inner.clone();
        let hits = detached(py, move || Ok(inner.closest_surface_points(&query)))?;
        let mut p = Vec::with_capacity(hits.len() * 3);
        let mut n = Vec::with_capacity(hits.len() * 3);
        let mut d = Vec::with_capacity(hits.len());
        for h in &hits {
            match h {
                Some(h) => {
                    p.extend(h.point);
                    n.extend(h.inward_normal);
                    d.push(h.distance);
                }
                None => {
                    p.extend([f64::NAN; 3]);
                    n.extend([f64::NAN; 3]);
                    d.push(f64::NAN);
                }
            }
        }
        let rows = hits.len();
        let out = pyo3::types::PyDict::new(py);
        out.set_item("points", Array2::from_shape_vec((rows, 3), p).expect("shape").into_pyarray(py))?;
        out.set_item("normals", Array2::from_shape_vec((rows, 3), n).expect("shape").into_pyarray(py))?;
        out.set_item("distances", d.into_pyarray(py))?;
        Ok(out)
    }

    /// The largest distance from a contact of each grasp to the surface, m: `points` (n, 3) in
    /// grasps of `contacts_per_grasp` consecutive rows; returns (n / contacts_per_grasp,).
    fn contact_distances<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
        contacts_per_grasp: usize,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let query = rows3("points", &points)?;
        let inner = self.inner.clone();
        let distances = detached(py, move || inner.contact_distances(&query, contacts_per_grasp))?;
        Ok(distances.into_pyarray(py))
    }

    /// How far contacts may lie from the surface and still be on it, m.
    fn contact_tolerance(&self) -> f64 {
        self.inner.contact_tolerance()
    }

    fn __repr__(&self) -> String {
        format!(
            "<graspy._core.Mesh {} vertices, {} faces from {}>",
            self.inner.vertices().len(),
            self.inner.triangles().len(),
            self.inner.source.display()
        )
    }
}

fn parry_vector(x: f64, y: f64, z: f64) -> graspy_core::mesh::Vector {
    graspy_core::mesh::Vector::new(x, y, z)
}
