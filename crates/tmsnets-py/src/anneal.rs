//! Bindings of the simulated annealing over permutation (0,m,2)-nets (`tmsnets::search::anneal`)
//! and of the exhaustive search over translation-invariant nets (`tmsnets::search::shift`).

use crate::annealing::Options;
use crate::err;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tmsnets::search::anneal::{self, Moves, Params};
use tmsnets::search::shift;


/// Independent seeded annealing chains started from one (0,m,2)-net y; `run(moves)` advances
/// every chain (in parallel, GIL released), `best()` is the best net over the chains.
#[pyclass(name = "Annealer", module = "tmsnets._core")]
pub struct PyAnnealer {
    inner: anneal::Annealer,
}

crate::annealing::annealer_class!(PyAnnealer {
    /// Options (keywords, None for the default): penalty ("count", "linear", "quadratic"), t_hi,
    /// t_lo, cycle, focus, restore, flip.
    #[new]
    #[pyo3(signature = (m, y, seed=0, chains=2, **options))]
    fn new(py: Python<'_>, m: u32, y: Vec<u32>, seed: u64, chains: usize, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = Options::new(options)?.params(Params::default(), |o, d| Ok(Moves { flip: o.get("flip", d.flip)? }))?;
        let inner = py.detach(|| anneal::Annealer::new(m, y, seed, chains, p)).map_err(err)?;
        Ok(PyAnnealer { inner })
    }

    /// (penalty, t_hi, t_lo, cycle, focus, restore, flip) as used.
    #[getter]
    fn params(&self) -> (String, f64, f64, u64, f64, f64, f64) {
        let (p, t) = (&self.inner.chains[0].core.params, &self.inner.chains[0].core.params.schedule);
        (p.penalty.name().to_string(), t.t_hi, t.t_lo, t.cycle, t.focus, p.restore, p.moves.flip)
    }

    #[getter]
    fn m(&self) -> u32 {
        self.inner.chains[0].m
    }

    #[getter]
    fn chains(&self) -> usize {
        self.inner.chains.len()
    }
});

/// Whether y is a (0,m,2)-net (raises ValueError with the reason if not).
#[pyfunction]
fn check_permutation_net(py: Python<'_>, y: Vec<u32>, m: u32) -> PyResult<()> {
    py.detach(|| anneal::check_net(&y, m)).map_err(err)
}

/// Exhaustive search of the translation-invariant family (p, b) (optionally with the offsets' low
/// p bits fixed to `low`) for nets with d2 ≥ floor: (best d2 or None, y, nodes, complete).
/// `stop` (a StopToken) ends it early, incomplete.
#[pyfunction]
#[pyo3(signature = (m, p, b, floor, node_limit=u64::MAX, low=None, stop=None))]
#[allow(clippy::too_many_arguments)]
fn shift_search(
    py: Python<'_>,
    m: u32,
    p: u32,
    b: u32,
    floor: u64,
    node_limit: u64,
    low: Option<Vec<u32>>,
    stop: Option<&Bound<'_, crate::search::StopToken>>,
) -> PyResult<(Option<u64>, Vec<u32>, u64, bool)> {
    let mut s = shift::ShiftSearch::new(m, p, b).map_err(err)?;
    if let Some(low) = low {
        s = s.with_low(low).map_err(err)?;
    }
    let stop = crate::search::token(stop);
    let r = py.detach(|| s.run(floor, node_limit, &stop));
    Ok((r.best, r.y, r.nodes, r.complete))
}

/// The closed-form shift-invariant (0,m,2)-net for odd m (d2 = 2^m + 2 for m ≥ 11), or None.
#[pyfunction]
fn shift_odd_construction(m: u32) -> Option<Vec<u32>> {
    shift::odd_construction(m)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAnnealer>()?;
    m.add_function(wrap_pyfunction!(check_permutation_net, m)?)?;
    m.add_function(wrap_pyfunction!(shift_search, m)?)?;
    m.add_function(wrap_pyfunction!(shift_odd_construction, m)?)?;
    Ok(())
}
