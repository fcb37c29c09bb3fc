//! Bindings of the simulated annealing with nested digit flips over (0,m,s)-nets, s = 2 or 3
//! (`tmsnets::search::flip`).

use crate::annealing::Options;
use crate::err;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tmsnets::search::flip::{self, Moves, Params};

/// Independent seeded chains started from one (0,m,s)-net (row-major points, s = 2 or 3);
/// `run(moves)` advances every chain (in parallel, GIL released), `best()` is the best net.
#[pyclass(name = "FlipAnnealer", module = "tmsnets._core")]
pub struct PyFlipAnnealer {
    inner: flip::Annealer,
}

crate::annealing::annealer_class!(PyFlipAnnealer {
    /// Options (keywords, None for the default): penalty ("count", "linear", "quadratic"), t_hi,
    /// t_lo, cycle, focus, restore, bias, gap.
    #[new]
    #[pyo3(signature = (m, s, points, seed=0, chains=1, **options))]
    fn new(py: Python<'_>, m: u32, s: usize, points: Vec<u32>, seed: u64, chains: usize, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = Options::new(options)?.params(Params::default(), |o, d| Ok(Moves { bias: o.get("bias", d.bias)?, gap: o.get("gap", d.gap)? }))?;
        let inner = py.detach(|| flip::Annealer::new(m, s, points, seed, chains, p)).map_err(err)?;
        Ok(PyFlipAnnealer { inner })
    }

    /// Total points moved by the proposed moves (each move evaluates the pairs of these points).
    #[getter]
    fn moved(&self) -> u64 {
        self.inner.moved()
    }

    /// (penalty, t_hi, t_lo, cycle, focus, restore, bias, gap) as used.
    #[getter]
    fn params(&self) -> (String, f64, f64, u64, f64, f64, f64, f64) {
        let (p, t) = (&self.inner.chains[0].core.params, &self.inner.chains[0].core.params.schedule);
        (p.penalty.name().to_string(), t.t_hi, t.t_lo, t.cycle, t.focus, p.restore, p.moves.bias, p.moves.gap)
    }
});

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFlipAnnealer>()?;
    Ok(())
}
