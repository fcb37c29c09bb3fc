//! The paper's searches (Sects. 3.1, 3.2, 3.4 and Table 2) as branch and bound over a tree that
//! is cut into shards: disjoint subtrees named by their prefix, enumerated deterministically.
//! A driver (the Python package) runs shards on all cores or on many machines, checkpoints the
//! finished ones and merges their results; the merge does not depend on the order. The shape
//! common to every exhaustive search is the trait `ShardedSearch` (sharded.rs).

pub mod anneal;
pub mod annealing;
mod conditions;
pub mod digital;
pub mod flip;
pub mod matrix;
pub mod matrix3;
pub mod permutation;
pub mod sequence;
pub mod sequence_bound;
pub mod sequence_sat;
pub mod shift;
mod sharded;

pub use sharded::{merge, total_stats, ShardResult, ShardedSearch, Stats, StopToken};
pub(crate) use sharded::{push_digits, RowShard};
#[cfg(test)]
pub(crate) use sharded::testing;

