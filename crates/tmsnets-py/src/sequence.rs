//! Bindings of the progressive (0,2)-sequences: the exact analysis and the baselines (GIL released).

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tmsnets::construct::pmj;
use tmsnets::search::sequence_sat::{Reading, SequenceCnf};
use tmsnets::sequence;

fn err(e: tmsnets::Error) -> PyErr {
    PyValueError::new_err(e.0)
}

type Dist = Option<(u64, u64, usize, usize)>;

/// (m, bits, [(k, t, (d2, pairs, i, j) or None)], [first bad block per level or None], (n, d2, d2n, i, j)).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn sequence_analyze(
    py: Python<'_>,
    points: PyReadonlyArray2<u32>,
    bits: u32,
) -> PyResult<(u32, u32, Vec<(u32, u32, Dist)>, Vec<Option<usize>>, (u64, u64, u128, usize, usize))> {
    if points.shape()[1] != 2 {
        return Err(PyValueError::new_err(format!("a sequence has 2-D points, got {} columns", points.shape()[1])));
    }
    let owned;
    let v: &[u32] = match points.as_slice() {
        Ok(sl) => sl,
        Err(_) => {
            owned = points.as_array().iter().copied().collect::<Vec<u32>>();
            &owned
        }
    };
    let a = py.detach(|| sequence::analyze(v, bits)).map_err(err)?;
    let prefixes = a.prefixes.iter().map(|p| (p.k, p.t, p.dist.map(|d| (d.d2, d.count, d.pair.0, d.pair.1)))).collect();
    let w = a.worst;
    Ok((a.m, a.bits, prefixes, a.bad_block, (w.n, w.d2, w.d2n, w.pair.0, w.pair.1)))
}

/// A baseline sequence (pmj02, pmj02bn, sobol, sobol-owen): 2^m points, uint32 (2^m, 2).
#[pyfunction]
fn sequence_baseline<'py>(py: Python<'py>, name: &str, m: u32, seed: u64) -> PyResult<Bound<'py, PyArray2<u32>>> {
    let v = py.detach(|| pmj::by_name(name, m, seed)).map_err(err)?;
    let n = v.len() / 2;
    PyArray1::from_vec(py, v).reshape([n, 2])
}

/// The names of the baselines.
#[pyfunction]
fn sequence_baseline_names() -> Vec<&'static str> {
    pmj::NAMES.to_vec()
}

/// Every y-pairing rho of level l (at most `limit`) that keeps the first 2^l points a net on top of
/// Sobol's first 2^(l-1): one (rho(p) = p ^ w_l) means every (0,2)-sequence is an Owen scramble of
/// Sobol' in Sobol's labelling up to 2^l points (see search/sequence_bound.rs).
#[pyfunction]
/// `scan`: test every candidate pair instead of walking the y digits (the slow reference).
#[pyo3(signature = (level, limit=4, scan=false))]
fn sequence_pairings(py: Python<'_>, level: u32, limit: usize, scan: bool) -> PyResult<Vec<Vec<u32>>> {
    py.detach(|| tmsnets::search::sequence_bound::pairings(level, limit, scan)).map_err(err)
}

/// The clauses of "every prefix k = 1..m reaches r" over the flips of an Owen scramble of Sobol'
/// (search/sequence_sat.rs). `construct`: read cells by their nearest points (a model is a real
/// sequence); otherwise by their farthest (no model proves that no sequence reaches r).
#[pyclass(name = "SequenceCnf", module = "tmsnets._core")]
pub struct PySequenceCnf {
    inner: SequenceCnf,
}

#[pymethods]
impl PySequenceCnf {
    #[new]
    #[pyo3(signature = (m, target, cells, construct=false, lazy=false))]
    fn new(py: Python<'_>, m: u32, target: &str, cells: u32, construct: bool, lazy: bool) -> PyResult<Self> {
        let reading = if construct { Reading::Nearest } else { Reading::Farthest };
        let build = if lazy { SequenceCnf::lazy } else { SequenceCnf::new };
        let inner = py.detach(|| build(m, target, cells, reading)).map_err(err)?;
        Ok(PySequenceCnf { inner })
    }

    /// (pairs whose clauses are in, all pairs).
    #[getter]
    fn pairs(&self) -> (usize, usize) {
        self.inner.pairs()
    }

    /// Add the clauses of these pairs (i < j); those already in are skipped.
    fn add_pairs(&mut self, py: Python<'_>, pairs: Vec<(u32, u32)>) -> PyResult<()> {
        let n = 1u32 << self.inner.m;
        if let Some(&(i, j)) = pairs.iter().find(|&&(i, j)| !(i < j && j < n)) {
            return Err(PyValueError::new_err(format!("a pair needs i < j < {n}, got ({i}, {j})")));
        }
        py.detach(|| pairs.iter().for_each(|&(i, j)| self.inner.add_pair(i, j)));
        Ok(())
    }

    /// The pairs whose clauses these flip literals violate (every pair, in or not).
    fn violated_pairs(&self, py: Python<'_>, flips: Vec<i32>) -> PyResult<Vec<(u32, u32)>> {
        py.detach(|| self.inner.violated_pairs(&flips)).map_err(err)
    }

    /// The clause literals from this offset on (each clause ending with 0), as int32.
    fn clauses_from<'py>(&self, py: Python<'py>, offset: usize) -> Bound<'py, PyArray1<i32>> {
        PyArray1::from_slice(py, &self.inner.clauses[offset.min(self.inner.clauses.len())..])
    }

    /// Length of the clause literal array (the offset of the next clause).
    #[getter]
    fn nliterals(&self) -> usize {
        self.inner.clauses.len()
    }

    #[getter]
    fn nvars(&self) -> i32 {
        self.inner.nvars
    }

    /// Number of flip variables (1..=nflips; the rest are auxiliary).
    #[getter]
    fn nflips(&self) -> usize {
        self.inner.nodes().len()
    }

    /// Every clause, each ending with 0 (DIMACS order), as int32.
    fn clauses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        PyArray1::from_slice(py, &self.inner.clauses)
    }

    /// The points of a model (signed literals) at their cell centres: uint32 (2^m, 2), label order.
    fn realize<'py>(&self, py: Python<'py>, model: Vec<i32>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let pts = self.inner.realize(&model).map_err(err)?;
        let n = pts.len();
        PyArray1::from_vec(py, pts.into_iter().flatten().collect()).reshape([n, 2])
    }

    /// The flip literals of an Owen scramble of Sobol' given as uint32 points in Sobol's labelling.
    fn literals_of(&self, points: PyReadonlyArray2<u32>) -> PyResult<Vec<i32>> {
        let a = points.as_array();
        if a.ncols() != 2 {
            return Err(PyValueError::new_err(format!("a sequence has 2-D points, got {} columns", a.ncols())));
        }
        let pts: Vec<[u32; 2]> = a.rows().into_iter().map(|r| [r[0], r[1]]).collect();
        self.inner.literals_of(&pts).map_err(err)
    }

    /// Whether the clauses hold for these flip literals (exact, by propagation).
    fn admits(&self, py: Python<'_>, flips: Vec<i32>) -> bool {
        py.detach(|| self.inner.admits(&flips))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySequenceCnf>()?;
    m.add_function(wrap_pyfunction!(sequence_pairings, m)?)?;
    m.add_function(wrap_pyfunction!(sequence_analyze, m)?)?;
    m.add_function(wrap_pyfunction!(sequence_baseline, m)?)?;
    m.add_function(wrap_pyfunction!(sequence_baseline_names, m)?)?;
    Ok(())
}
