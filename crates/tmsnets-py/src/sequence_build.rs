//! Bindings of the progressive (0,2)-sequence optimiser (`tmsnets::search::sequence`).

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tmsnets::search::sequence::{self, Optimizer, Params};

use crate::annealing::Options;
use crate::search::{token, StopToken};

fn err(e: tmsnets::Error) -> PyErr {
    PyValueError::new_err(e.0)
}

fn to_array<'py>(py: Python<'py>, pts: &[[u32; 2]]) -> PyResult<Bound<'py, PyArray2<u32>>> {
    let flat: Vec<u32> = pts.iter().flat_map(|p| *p).collect();
    numpy::PyArray1::from_vec(py, flat).reshape([pts.len(), 2])
}

fn from_array(points: &PyReadonlyArray2<u32>) -> PyResult<Vec<[u32; 2]>> {
    let a = points.as_array();
    if a.shape()[1] != 2 {
        return Err(PyValueError::new_err("points must have shape (N, 2)"));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// Independent annealing chains, one per set, each a (0,2)-sequence of 2^m points (uint32 coordinates).
/// `run(moves)` advances every chain (in parallel, GIL released; Ctrl-C through `request_stop`).
#[pyclass(name = "SequenceOptimizer", module = "tmsnets._core")]
pub struct PySequenceOptimizer {
    inner: Optimizer,
}

#[pymethods]
impl PySequenceOptimizer {
    /// Options (keywords, None for the default): t_hi, t_lo, cycle, focus, deep, coarse,
    /// from_level, grow, aim, floor (the smallest s_M the full set keeps, an int), hold (the first
    /// levels kept at least at the start's s_k), keep (a list: the least s_k of level k = 1, 2, ..., ints).
    #[new]
    /// `start`: a (0,2)-sequence of 2^m points (uint32 (2^m, 2)) every set starts from, instead of
    /// Sobol' scrambled per set; `start_scramble` leading digits of it Owen-scrambled per set.
    #[pyo3(signature = (m, sets=1, seed=0, start=None, start_scramble=0, **options))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        m: u32,
        sets: usize,
        seed: u64,
        start: Option<PyReadonlyArray2<u32>>,
        start_scramble: u32,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (o, d) = (Options::new(options)?, Params::default());
        let p = Params {
            schedule: o.schedule(d.schedule)?,
            deep: o.get("deep", d.deep)?,
            coarse: o.get("coarse", d.coarse)?,
            from: o.get("from_level", d.from)?,
            grow: o.get("grow", d.grow)?,
            aim: o.get("aim", d.aim)?,
            floor: o.get("floor", d.floor)?,
            hold: o.get("hold", d.hold)?,
            keep: o.get("keep", d.keep)?,
        };
        o.done()?;
        let start = start.map(|a| from_array(&a)).transpose()?;
        if let Some(s) = &start {
            if s.len() != 1usize.checked_shl(m).unwrap_or(0) {
                return Err(PyValueError::new_err(format!("the start has {} points, not 2^{m}", s.len())));
            }
        }
        let inner = py
            .detach(|| match &start {
                Some(s) => Optimizer::from_start(s, sets, seed, start_scramble, p),
                None => Optimizer::new(m, sets, seed, p),
            })
            .map_err(err)?;
        Ok(PySequenceOptimizer { inner })
    }

    /// A saved state (from `save`).
    #[staticmethod]
    fn restore(py: Python<'_>, words: Vec<u64>) -> PyResult<Self> {
        let inner = py.detach(|| Optimizer::restore(&words)).map_err(err)?;
        Ok(PySequenceOptimizer { inner })
    }

    /// Every chain makes up to `moves` more moves (stops early when `stop` is set).
    #[pyo3(signature = (moves, stop=None))]
    fn run(&mut self, py: Python<'_>, moves: u64, stop: Option<&Bound<'_, StopToken>>) {
        let (inner, stop) = (&mut self.inner, token(stop));
        py.detach(|| inner.run(moves, stop.flag()));
    }

    /// Every chain runs until it has made `total` moves in all (or until `stop` is set).
    #[pyo3(signature = (total, stop=None))]
    fn run_to(&mut self, py: Python<'_>, total: u64, stop: Option<&Bound<'_, StopToken>>) {
        let (inner, stop) = (&mut self.inner, token(stop));
        py.detach(|| inner.run_to(total, stop.flag()));
    }

    /// The whole state as u64 words.
    fn save(&self, py: Python<'_>) -> Vec<u64> {
        let inner = &self.inner;
        py.detach(|| inner.save())
    }

    /// The best points of set `k`, uint32 (2^m, 2).
    fn best_points<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let c = self.inner.chains.get(k).ok_or_else(|| PyValueError::new_err(format!("no set {k}")))?;
        to_array(py, &c.best_pts)
    }

    /// The current points of set `k`.
    fn points<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let c = self.inner.chains.get(k).ok_or_else(|| PyValueError::new_err(format!("no set {k}")))?;
        to_array(py, c.points())
    }

    /// Per set: (moves, accepted, energy, conflicted points, temperature, best s_k per level as
    /// Python ints: s_k = d2_k · 2^k on the 2^32 grid).
    #[allow(clippy::type_complexity)]
    fn status(&self) -> Vec<(u64, u64, i64, usize, f64, Vec<u128>)> {
        self.inner
            .chains
            .iter()
            .map(|c| (c.moves, c.accepted, c.energy(), c.conflicted(), c.temperature(), c.best_s.clone()))
            .collect()
    }

    /// (t_hi, t_lo, cycle, focus, deep, coarse, from_level, grow, aim) as used.
    #[getter]
    fn params(&self) -> (f64, f64, u64, f64, u32, u32, u32, u64, bool) {
        let (p, t) = (self.inner.chains[0].params(), &self.inner.chains[0].params().schedule);
        (t.t_hi, t.t_lo, t.cycle, t.focus, p.deep, p.coarse, p.from, p.grow, p.aim)
    }

    #[getter]
    fn m(&self) -> u32 {
        self.inner.m
    }

    #[getter]
    fn sets(&self) -> usize {
        self.inner.chains.len()
    }

    /// Total moves over all sets.
    #[getter]
    fn moves(&self) -> u64 {
        self.inner.chains.iter().map(|c| c.moves).sum()
    }
}

/// Raise ValueError unless `points` (uint32 (2^M, 2)) is a (0,2)-sequence (counted).
#[pyfunction]
fn check_sequence(py: Python<'_>, points: PyReadonlyArray2<u32>) -> PyResult<()> {
    let p = from_array(&points)?;
    py.detach(|| sequence::check_sequence(&p)).map_err(err)
}

/// s_k = d2_k · 2^k of every prefix level k = 1..M (exact integers).
#[pyfunction]
fn sequence_prefix_quality(py: Python<'_>, points: PyReadonlyArray2<u32>) -> PyResult<Vec<u128>> {
    let p = from_array(&points)?;
    if p.len() < 2 || !p.len().is_power_of_two() {
        return Err(PyValueError::new_err("a sequence needs 2^M points, M ≥ 1"));
    }
    Ok(py.detach(|| sequence::prefix_quality(&p)))
}

/// 2^m points continuing `points` (any (0,2)-sequence of 2^k points, first put in Sobol's labelling,
/// which keeps every prefix's points): the Owen scramble of Sobol' it is, where the prefix fixes it,
/// seeded random flips elsewhere.
#[pyfunction]
#[pyo3(signature = (points, m, seed=0))]
fn extend_sequence<'py>(py: Python<'py>, points: PyReadonlyArray2<u32>, m: u32, seed: u64) -> PyResult<Bound<'py, PyArray2<u32>>> {
    let p = from_array(&points)?;
    let e = py.detach(|| sequence::extend(&p, m, seed)).map_err(err)?;
    to_array(py, &e)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySequenceOptimizer>()?;
    m.add_function(wrap_pyfunction!(extend_sequence, m)?)?;
    m.add_function(wrap_pyfunction!(check_sequence, m)?)?;
    m.add_function(wrap_pyfunction!(sequence_prefix_quality, m)?)?;
    Ok(())
}
