//! What the annealer bindings (anneal.rs, flip.rs, sequence_build.rs) share.
//!
//! Their keyword options (the schedule, the penalty by name), and the methods of a class wrapping a
//! `tmsnets::search::annealing::Annealer` (run, best, status, moves).

use pyo3::exceptions::PyTypeError;
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tmsnets::search::annealing::{Params, Penalty, Schedule};

/// The keyword options of an annealer's constructor (`**options`), taken by name: an absent one or
/// None is the core's default, and `done` refuses any keyword left over.
pub(crate) struct Options<'py>(Option<Bound<'py, PyDict>>);

impl<'py> Options<'py> {
    /// A copy of the keywords given (so that taking them leaves the caller's dict alone).
    pub(crate) fn new(kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        Ok(Options(kwargs.map(|d| d.copy()).transpose()?))
    }

    /// The option `name`, or `default` if it is absent or None.
    pub(crate) fn get<T: FromPyObjectOwned<'py>>(&self, name: &str, default: T) -> PyResult<T> {
        let Some(d) = &self.0 else { return Ok(default) };
        let Some(v) = d.get_item(name)? else { return Ok(default) };
        d.del_item(name)?;
        if v.is_none() {
            return Ok(default);
        }
        v.extract::<T>().map_err(|e| PyTypeError::new_err(format!("{name}: {}", Into::<PyErr>::into(e))))
    }

    /// t_hi, t_lo, cycle and focus.
    pub(crate) fn schedule(&self, d: Schedule) -> PyResult<Schedule> {
        Ok(Schedule { t_hi: self.get("t_hi", d.t_hi)?, t_lo: self.get("t_lo", d.t_lo)?, cycle: self.get("cycle", d.cycle)?, focus: self.get("focus", d.focus)? })
    }

    /// A net annealer's parameters: penalty (by name), the schedule, restore, and the moves' own
    /// from `moves`; then `done`.
    pub(crate) fn params<M>(self, d: Params<M>, moves: impl FnOnce(&Self, M) -> PyResult<M>) -> PyResult<Params<M>> {
        let penalty = Penalty::parse(&self.get("penalty", d.penalty.name().to_string())?).map_err(crate::err)?;
        let p = Params { penalty, schedule: self.schedule(d.schedule)?, restore: self.get("restore", d.restore)?, moves: moves(&self, d.moves)? };
        self.done()?;
        Ok(p)
    }

    /// TypeError if a keyword was given that no option took.
    pub(crate) fn done(self) -> PyResult<()> {
        match self.0.and_then(|d| d.keys().iter().next()) {
            Some(k) => Err(PyTypeError::new_err(format!("unexpected keyword argument {}", k.repr()?))),
            None => Ok(()),
        }
    }
}

/// `#[pymethods] impl $class { ... }`: the methods given, plus those every annealer class has
/// (its field `inner` is an `Annealer`). One methods block per class is all PyO3 allows.
macro_rules! annealer_class {
    ($class:ident { $($extra:tt)* }) => {
        #[pyo3::pymethods]
        impl $class {
            $($extra)*

            /// Every chain makes `moves` more moves.
            fn run(&mut self, py: pyo3::Python<'_>, moves: u64) {
                let inner = &mut self.inner;
                py.detach(|| inner.run(moves));
            }

            /// (d2, pairs at d2, the net (y, or the points row-major), chain index) of the best net so far.
            fn best(&self) -> (u64, u64, Vec<u32>, usize) {
                let b = self.inner.best();
                (b.d2, b.count, b.net, b.chain)
            }

            /// Per chain: (moves, accepted, target, energy, conflicted points, temperature, best d2, best count).
            #[allow(clippy::type_complexity)]
            fn status(&self) -> Vec<(u64, u64, u64, i64, usize, f64, u64, u64)> {
                self.inner
                    .status()
                    .into_iter()
                    .map(|c| (c.moves, c.accepted, c.target, c.energy, c.conflicted, c.temperature, c.best_d2, c.best_count))
                    .collect()
            }

            /// Total moves over all chains.
            #[getter]
            fn moves(&self) -> u64 {
                self.inner.moves()
            }
        }
    };
}
pub(crate) use annealer_class;
