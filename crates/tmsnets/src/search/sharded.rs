//! The shape of every exhaustive search: a tree of integer prefixes cut into shards, one shard
//! run at a time with a stop token the caller owns, and a merge that does not depend on order.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A cancellation token: the caller keeps a clone and calls `stop` (the Python driver does on
/// Ctrl-C); running shards notice it, return early and mark themselves incomplete.
#[derive(Clone, Debug, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    #[inline]
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// The flag itself, for loops that poll an `&AtomicBool` (the annealers).
    pub fn flag(&self) -> &AtomicBool {
        &self.0
    }
}

/// An exhaustive search whose tree nodes are prefixes of u32 values (rows of a matrix, values of
/// a permutation, …). Implementors say which values may follow a prefix and how to search the
/// subtree below one; shards, prefix checks and parallel runs come with the trait.
pub trait ShardedSearch: Sync {
    /// What an optimum is (matrix columns, a permutation, …).
    type Optimum: Clone + Send;

    /// The values that may follow `prefix`, in increasing order (the children of a node).
    fn children(&self, prefix: &[u32]) -> Vec<u32>;

    /// Whether `v` may follow `prefix`; override when it is cheaper than listing the children.
    fn allows(&self, prefix: &[u32], v: u32) -> bool {
        self.children(prefix).binary_search(&v).is_ok()
    }

    /// The length of a complete prefix (a leaf).
    fn max_depth(&self) -> usize;

    /// Search the subtree below a valid `prefix` for every candidate with d2 ≥ `floor` attaining
    /// the subtree's maximum; return early, incomplete, once `stop` is set.
    fn run_shard(&self, prefix: &[u32], floor: u64, stop: &StopToken) -> ShardResult<Self::Optimum>;

    /// Every valid prefix of `depth` values (at most `max_depth`), in depth-first order: the shards.
    fn shards(&self, depth: usize) -> Vec<Vec<u32>> {
        fn walk<S: ShardedSearch + ?Sized>(s: &S, prefix: &mut Vec<u32>, depth: usize, out: &mut Vec<Vec<u32>>) {
            if prefix.len() == depth {
                out.push(prefix.clone());
                return;
            }
            for v in s.children(prefix) {
                prefix.push(v);
                walk(s, prefix, depth, out);
                prefix.pop();
            }
        }
        let mut out = Vec::new();
        walk(self, &mut Vec::new(), depth.min(self.max_depth()), &mut out);
        out
    }

    /// Whether every value of `prefix` may follow the ones before it.
    fn is_valid_prefix(&self, prefix: &[u32]) -> bool {
        prefix.len() <= self.max_depth() && (0..prefix.len()).all(|k| self.allows(&prefix[..k], prefix[k]))
    }

    /// Run many shards in parallel (rayon, one shard per task); results in shard order.
    fn run_shards(&self, prefixes: &[Vec<u32>], floor: u64, stop: &StopToken) -> Vec<ShardResult<Self::Optimum>> {
        prefixes.par_iter().with_max_len(1).map(|p| self.run_shard(p, floor, stop)).collect()
    }
}

/// Counters of one shard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stats {
    /// Tree nodes visited (partial prefixes and leaves).
    pub nodes: u64,
    /// Nodes cut off by the distance bound.
    pub pruned: u64,
    /// Complete candidates whose exact d2 was computed.
    pub leaves: u64,
    /// Nodes visited at each depth (for profiling the tree).
    pub by_depth: [u64; 33],
}

impl Default for Stats {
    fn default() -> Self {
        Stats { nodes: 0, pruned: 0, leaves: 0, by_depth: [0; 33] }
    }
}

impl Stats {
    pub fn add(&mut self, o: &Stats) {
        self.nodes += o.nodes;
        self.pruned += o.pruned;
        self.leaves += o.leaves;
        for (a, b) in self.by_depth.iter_mut().zip(&o.by_depth) {
            *a += b;
        }
    }
}

/// What a shard found: the largest d2 ≥ the floor it was given (None if no candidate reached the
/// floor), every candidate attaining it, and whether the shard ran to the end.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShardResult<T> {
    pub best: Option<u64>,
    pub optima: Vec<T>,
    pub stats: Stats,
    pub complete: bool,
}

impl<T> ShardResult<T> {
    pub fn new() -> Self {
        ShardResult { best: None, optima: Vec::new(), stats: Stats::default(), complete: true }
    }

    /// Record a candidate with exact distance d2, given that it reached the floor.
    pub fn offer(&mut self, d2: u64, candidate: impl FnOnce() -> T) {
        match self.best {
            Some(b) if d2 < b => {}
            Some(b) if d2 == b => self.optima.push(candidate()),
            _ => {
                self.best = Some(d2);
                self.optima.clear();
                self.optima.push(candidate());
            }
        }
    }
}

impl<T> Default for ShardResult<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Merge shard results: the overall maximum and every optimum attaining it, in shard order.
pub fn merge<T: Clone>(results: &[ShardResult<T>]) -> ShardResult<T> {
    let mut out = ShardResult::new();
    out.best = results.iter().filter_map(|r| r.best).max();
    for r in results {
        out.stats.add(&r.stats);
        out.complete &= r.complete;
        if r.best.is_some() && r.best == out.best {
            out.optima.extend(r.optima.iter().cloned());
        }
    }
    out
}

/// Total counters of a set of shard results.
pub fn total_stats<T>(results: &[ShardResult<T>]) -> Stats {
    let mut s = Stats::default();
    results.iter().for_each(|r| s.add(&r.stats));
    s
}

/// The state of a row-by-row search inside one shard (the 2-D and 3-D matrix searches): the
/// shard's root is rebuilt row by row, cut as one node if the bound already prunes it, and
/// searched depth first below.
pub(crate) trait RowShard {
    fn push_row(&mut self, k: usize, r: u32);
    fn bound_prunes(&mut self, k: usize) -> bool;
    fn descend(&mut self, k: usize);
    fn result(&mut self) -> &mut ShardResult<Vec<u32>>;

    fn search_below(&mut self, prefix: &[u32]) {
        for (k, &r) in prefix.iter().enumerate() {
            self.push_row(k, r);
        }
        if !prefix.is_empty() && self.bound_prunes(prefix.len()) {
            let st = &mut self.result().stats;
            st.nodes += 1;
            st.pruned += 1;
            return;
        }
        self.descend(prefix.len());
    }

    /// The children of a node at depth k: rows failing `keep` or cut by the bound count as
    /// pruned, the others are searched; stops once the shard is stopped.
    fn expand(&mut self, k: usize, rows: Vec<u32>, keep: impl Fn(u32) -> bool) {
        for r in rows {
            if !keep(r) {
                self.result().stats.pruned += 1;
                continue;
            }
            self.push_row(k, r);
            if self.bound_prunes(k + 1) {
                self.result().stats.pruned += 1;
                continue;
            }
            self.descend(k + 1);
            if !self.result().complete {
                return;
            }
        }
    }
}

/// Level a+1 of the digits of every point from level a and the new row r: digit = parity(r & i),
/// built by doubling (digit(i + 2^b) = digit(i) ^ bit b of r) rather than a popcount per point,
/// which the baseline x86-64 target has no instruction for. The levels hold 2^m points.
pub(crate) fn push_digits(levels: &mut [Vec<u16>], a: usize, r: u32) {
    let (lo, hi) = levels.split_at_mut(a + 1);
    let out = &mut hi[0];
    debug_assert!(out.len().is_power_of_two());
    out[0] = 0;
    let mut len = 1;
    while len < out.len() {
        let bit = (r >> len.trailing_zeros() & 1) as u16;
        let (done, next) = out.split_at_mut(len);
        for (o, &d) in next[..len].iter_mut().zip(done.iter()) {
            *o = d ^ bit;
        }
        len *= 2;
    }
    for (o, &prev) in out.iter_mut().zip(&lo[a]) {
        *o |= prev << 1;
    }
}

/// Test helpers shared by the searches' tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;

    /// Every shard of `depth`, merged: (best, optima sorted), checked complete and without repeats.
    pub(crate) fn solve<S: ShardedSearch<Optimum = Vec<u32>>>(s: &S, depth: usize, floor: u64) -> (Option<u64>, Vec<Vec<u32>>) {
        let res = merge(&s.run_shards(&s.shards(depth), floor, &StopToken::new()));
        assert!(res.complete);
        let mut opt = res.optima;
        opt.sort();
        assert!(opt.windows(2).all(|w| w[0] != w[1]), "an optimum reported twice");
        (res.best, opt)
    }

    /// The largest score and every item attaining it, sorted: the plain enumerations' answer.
    pub(crate) fn all_best<T: Ord>(items: impl Iterator<Item = (u64, T)>) -> (u64, Vec<T>) {
        let mut best = 0;
        let mut all = Vec::new();
        for (d, item) in items {
            if d > best {
                best = d;
                all.clear();
            }
            if d == best {
                all.push(item);
            }
        }
        all.sort();
        (best, all)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy search: every sequence of `len` bits, d2 = the number of ones (so the optimum is all ones).
    struct Bits {
        len: usize,
    }

    impl ShardedSearch for Bits {
        type Optimum = Vec<u32>;
        fn children(&self, prefix: &[u32]) -> Vec<u32> {
            if prefix.len() < self.len { vec![0, 1] } else { vec![] }
        }
        fn max_depth(&self) -> usize {
            self.len
        }
        fn run_shard(&self, prefix: &[u32], floor: u64, stop: &StopToken) -> ShardResult<Vec<u32>> {
            let mut res = ShardResult::new();
            let free = self.len - prefix.len();
            for tail in 0u32..1 << free {
                if stop.is_stopped() {
                    res.complete = false;
                    return res;
                }
                res.stats.nodes += 1;
                let y: Vec<u32> = prefix.iter().copied().chain((0..free).map(|b| tail >> b & 1)).collect();
                let d2 = y.iter().map(|&v| v as u64).sum();
                if d2 >= floor {
                    res.offer(d2, || y);
                }
            }
            res
        }
    }

    #[test]
    fn shards_cover_the_tree_and_merge_is_order_free() {
        let s = Bits { len: 5 };
        for depth in 0..=6 {
            let sh = s.shards(depth);
            assert_eq!(sh.len(), 1 << depth.min(5));
            assert!(sh.iter().all(|p| s.is_valid_prefix(p)));
            let stop = StopToken::new();
            let mut res = s.run_shards(&sh, 1, &stop);
            let a = merge(&res);
            res.reverse();
            let b = merge(&res);
            assert_eq!((a.best, a.stats.nodes, a.complete), (Some(5), 32, true));
            assert_eq!((b.best, b.optima.clone()), (a.best, a.optima.clone()));
            assert_eq!(a.optima, vec![vec![1; 5]]);
        }
        assert!(!s.is_valid_prefix(&[2]));
        assert!(!s.is_valid_prefix(&[0; 6]));
    }

    #[test]
    fn push_digits_is_the_parity_of_row_and_index() {
        let mut rng = crate::bits::SplitMix64(11);
        for m in 0..=10u32 {
            let n = 1usize << m;
            let mut levels = vec![vec![0u16; n]; 3];
            let rows = [rng.next_u64() as u32 & crate::mask(m), rng.next_u64() as u32 & crate::mask(m)];
            push_digits(&mut levels, 0, rows[0]);
            push_digits(&mut levels, 1, rows[1]);
            for i in 0..n {
                let d = |r: u32| ((r & i as u32).count_ones() & 1) as u16;
                assert_eq!(levels[1][i], d(rows[0]));
                assert_eq!(levels[2][i], 2 * d(rows[0]) + d(rows[1]));
            }
        }
    }

    #[test]
    fn a_stopped_token_makes_shards_incomplete() {
        let s = Bits { len: 4 };
        let stop = StopToken::new();
        let other = stop.clone();
        assert!(merge(&s.run_shards(&s.shards(1), 1, &stop)).complete);
        other.stop();
        assert!(stop.is_stopped());
        assert!(!merge(&s.run_shards(&s.shards(1), 1, &stop)).complete);
        // A fresh token is independent of the stopped one.
        assert!(merge(&s.run_shards(&s.shards(1), 1, &StopToken::new())).complete);
    }
}
