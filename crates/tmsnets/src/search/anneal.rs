//! Simulated annealing over permutation-generated (0,m,2)-nets y = σ(x), with moves that keep the
//! net property, maximising the squared toroidal minimum distance d2.
//!
//! # The move (after Ahmed & Wonka, "Optimizing Dyadic Nets", SIGGRAPH 2021)
//!
//! For a level a ∈ 1..=m, the *double box* of point (x, y) is the set of grid points (x', y') with
//! x' >> a = x >> a and y' >> (m+1−a) = y >> (m+1−a): a box of 2^a × 2^(m+1−a) grid points, i.e.
//! the union of two elementary intervals of volume 2^−m. In a (0,m,2)-net it holds exactly two
//! points, (x, y) and its *partner* (x', y'). The move exchanges their y values:
//! (x, y), (x', y') → (x, y'), (x', y). (Ahmed & Wonka's `swap(k, stratum)` with k = a − 1: the two
//! points of sibling strata of stratification k.) As a point set, the pair is replaced by the other
//! two corners of its bounding rectangle; each point moves by |x − x'| < 2^a horizontally, or
//! equivalently by |y − y'| < 2^(m+1−a) vertically, so extreme levels make tiny moves.
//!
//! **Proof that the move keeps t = 0.** The elementary intervals of volume 2^−m are the cells
//! (x >> k, y >> (m−k)) of the shapes k = 0..=m. Take a shape k.
//! - If k ≥ a: x >> k = x' >> k (both equal (x >> a) >> (k−a)). After the move the point in column
//!   x lies in cell (x >> k, y' >> (m−k)) = (x' >> k, y' >> (m−k)), the old cell of the partner,
//!   and vice versa: the two points exchange their cells; every cell keeps its count.
//! - If k < a: m−k ≥ m+1−a, so y >> (m−k) = y' >> (m−k) (both are y >> (m+1−a) shifted further):
//!   each point stays in its own cell.
//!
//! So every elementary interval holds exactly as many points as before: a (0,m,2)-net stays one
//! (and the move is its own inverse: the two points are still partners at level a afterwards).
//!
//! # Bookkeeping
//!
//! `q[k][id]` is the point (column x) in cell id = (x with its low k bits cleared) | (y >> (m−k))
//! of shape k, for k = 1..=m (q[m] is σ⁻¹). A move at level a exchanges two entries in each of
//! q[a..=m] and nothing else (by the proof above), so it costs O(m); the partner of x at level a is
//! q[a][id ^ 1] (the other shape-a cell of the double box), O(1).
//!
//! # Objective and incremental evaluation
//!
//! For a target D (the best d2 so far + 1) the energy is E = Σ w(d²) over the unordered pairs at
//! squared toroidal distance d² < D, with w = 1 (`Penalty::Count`), w = D − d² (`Linear`) or
//! w = ⌈(D − d²)²/D⌉ (`Quadratic`, the default: it tolerates near misses and punishes close pairs). With
//! D = d2 + 1 and w = 1, E is the number of pairs at the minimum distance: the lexicographic
//! objective (maximise d2, then minimise the pairs attaining it), extended to states below d2 so
//! that annealing can pass through them. E = 0 means d2 ≥ D: the exact d2 is then recomputed with
//! `crate::distance::min_distance2`, recorded as the chain's best, and D is raised to d2 + 1.
//!
//! The neighbour grid is the shape k0 = ⌊m/2⌋, whose cells (2^k0 × 2^(m−k0)) hold exactly one point
//! each — it is q[k0] itself, kept exact by every move. A point's pairs with d² < D lie within
//! √(D−1) per axis: about 3 × 3 cells. A move changes only the two exchanged points, and the
//! distance between them is unchanged, so ΔE = S'(i) + S'(j) − S(i) − S(j), where S(p) sums w over
//! p's neighbours: O(1) per move, independent of n. Per point the number of neighbours at d² < D
//! is kept (`cc`) with the set of points in conflict, so that moves can be aimed at them.
//!
//! # Determinism
//!
//! Each chain has its own xoshiro256++ stream seeded from (seed, chain index) and runs a given
//! number of moves; chains run in parallel (rayon) but never interact, and the overall best is the
//! largest d2, then fewest pairs at it, then the lowest chain index. So the result depends only on
//! (start, seed, chains, parameters, moves per chain), not on the number of threads.

use super::annealing::{self, metropolis, Core};
use crate::isqrt;
use crate::{bail, distance, Result};

pub use super::annealing::{chain_seed, Penalty, Schedule};

/// The parameters of this annealer's own moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moves {
    /// Probability that a move is a nested digit flip of y (see `step_flip`) instead of a swap.
    pub flip: f64,
}

/// Annealing parameters (per chain).
pub type Params = annealing::Params<Moves>;

impl Default for Params {
    fn default() -> Self {
        Params::new(Schedule { t_hi: 0.003, t_lo: 0.0001, cycle: 4_000_000, focus: 0.95 }, Moves { flip: 0.0 })
    }
}

/// The chains' generator (xoshiro256++), shared with the other searches.
pub use crate::bits::Rng;

/// Check that y is a (0,m,2)-net (permutation and every elementary interval once), in O(n m).
pub fn check_net(y: &[u32], m: u32) -> Result<()> {
    crate::net::check_permutation(y, m)?;
    let n = 1usize << m;
    let mut seen = vec![false; n];
    for k in 1..m {
        seen.iter_mut().for_each(|s| *s = false);
        for (x, &v) in y.iter().enumerate() {
            let id = cell_id(x as u32, v, m, k) as usize;
            if std::mem::replace(&mut seen[id], true) {
                bail!("y is not a (0,{m},2)-net: two points in one elementary interval of shape {k}");
            }
        }
    }
    Ok(())
}

use crate::bits::cell_id;

/// One annealing chain: a net, its cell tables, the energy bookkeeping and its best net.
#[derive(Clone, Debug)]
pub struct Chain {
    pub m: u32,
    n: u32,
    k0: u32,
    y: Vec<u32>,
    /// q[k][cell] = the column x of the point in that cell of shape k (q[0] unused).
    q: Vec<Vec<u32>>,
    /// The target, energy, conflict set, generator, counters, cycle and best (d2, pairs at d2).
    pub core: Core<Moves>,
    /// The best net found.
    pub best_y: Vec<u32>,
    // Scratch lists of conflicting neighbours found while evaluating a move.
    before: Vec<u32>,
    after: Vec<u32>,
    // Scratch for flips: the moved columns.
    block: Vec<u32>,
}

impl Chain {
    /// A chain started from the (0,m,2)-net y, seeded. Errors if y is not a (0,m,2)-net.
    pub fn new(m: u32, y: Vec<u32>, seed: u64, params: Params) -> Result<Chain> {
        if !(2..=24).contains(&m) {
            bail!("annealing needs 2 ≤ m ≤ 24, got m = {m}");
        }
        check_net(&y, m)?;
        params.check()?;
        if !(0.0..=1.0).contains(&params.moves.flip) {
            bail!("flip must be in [0, 1]");
        }
        let n = 1u32 << m;
        let mut q = vec![Vec::new(); m as usize + 1];
        for k in 1..=m {
            let mut t = vec![0u32; n as usize];
            for (x, &v) in y.iter().enumerate() {
                t[cell_id(x as u32, v, m, k) as usize] = x as u32;
            }
            q[k as usize] = t;
        }
        let md = distance::min_distance2(&crate::net::permutation_points(&y), 2, m, true)?;
        let mut c = Chain {
            m,
            n,
            k0: (m / 2).max(1),
            best_y: y.clone(),
            y,
            q,
            core: Core::new(n as usize, seed, params, md.d2, md.count),
            before: Vec::with_capacity(64),
            after: Vec::with_capacity(64),
            block: Vec::new(),
        };
        c.set_target(md.d2 + 1);
        Ok(c)
    }

    pub fn y(&self) -> &[u32] {
        &self.y
    }

    /// Set the target D and rebuild the energy, the counts and the conflict set: O(n).
    fn set_target(&mut self, d: u64) {
        self.core.target = d;
        self.core.reach = isqrt(d.saturating_sub(1));
        self.core.conf.clear();
        let mut twice = 0i64;
        let mut scratch = std::mem::take(&mut self.before);
        for x in 0..self.n {
            scratch.clear();
            twice += self.scan(x, u32::MAX, &mut scratch);
            self.core.conf.cc[x as usize] = scratch.len() as u32;
            if !scratch.is_empty() {
                self.core.conf.insert(x);
            }
        }
        self.before = scratch;
        self.core.energy = twice / 2;
    }

    /// Σ w over the neighbours of point x (other than x and `skip`) at d² < D; pushes them to `out`.
    fn scan(&self, x: u32, skip: u32, out: &mut Vec<u32>) -> i64 {
        self.scan_at(x, self.y[x as usize], x, skip, out)
    }

    /// Σ w over the points other than `s1`, `s2` within d² < D of the grid point (px, py); pushes
    /// them to `out`. Only the positions of s1 and s2 may be out of date in the grid, so this also
    /// evaluates a move before it is made.
    fn scan_at(&self, px: u32, py: u32, s1: u32, s2: u32, out: &mut Vec<u32>) -> i64 {
        self.scan_with(px, py, |z| z == s1 || z == s2, out)
    }

    /// Σ w over the points z with !skip(z) within d² < D of the grid point (px, py); pushes them.
    #[inline]
    fn scan_with(&self, px: u32, py: u32, skip: impl Fn(u32) -> bool, out: &mut Vec<u32>) -> i64 {
        let (m, k0, n) = (self.m, self.k0, self.n as u64);
        let (px, py) = (px as u64, py as u64);
        let r = self.core.reach;
        // Cells of shape k0: 2^k0 wide (2^(m−k0) of them across), 2^(m−k0) high (2^k0 of them).
        let (wxb, wyb) = (k0, m - k0);
        let (nx, ny) = (1i64 << (m - k0), 1i64 << k0);
        let span = |p: u64, wb: u32, cells: i64| -> (i64, i64) {
            let lo = (p as i64 - r as i64) >> wb;
            let hi = (p as i64 + r as i64) >> wb;
            if hi - lo + 1 >= cells {
                (0, cells - 1)
            } else {
                (lo, hi)
            }
        };
        let (xlo, xhi) = span(px, wxb, nx);
        let (ylo, yhi) = span(py, wyb, ny);
        let q = &self.q[k0 as usize];
        let mut sum = 0i64;
        for cx in xlo..=xhi {
            let row = (cx.rem_euclid(nx) as u32) << k0;
            for cy in ylo..=yhi {
                let z = q[(row | cy.rem_euclid(ny) as u32) as usize];
                if skip(z) {
                    continue;
                }
                let dx = (z as u64).abs_diff(px);
                let dx = dx.min(n - dx);
                if dx > r {
                    continue;
                }
                let zy = self.y[z as usize] as u64;
                let dy = zy.abs_diff(py);
                let dy = dy.min(n - dy);
                let d2 = dx * dx + dy * dy;
                if d2 < self.core.target {
                    sum += self.core.weight(d2);
                    out.push(z);
                }
            }
        }
        sum
    }

    /// The partner of column x at level a (1..=m): the other point of its double box.
    #[inline]
    pub fn partner(&self, x: u32, a: u32) -> u32 {
        let id = cell_id(x, self.y[x as usize], self.m, a);
        self.q[a as usize][(id ^ 1) as usize]
    }

    /// Exchange the y values of columns i and j, partners at level a (see the module docs).
    pub fn swap(&mut self, i: u32, j: u32, a: u32) {
        let m = self.m;
        let (yi, yj) = (self.y[i as usize], self.y[j as usize]);
        debug_assert_eq!(self.partner(i, a), j);
        for k in a..=m {
            let ci = cell_id(i, yi, m, k) as usize;
            let cj = cell_id(j, yj, m, k) as usize;
            self.q[k as usize].swap(ci, cj);
        }
        self.y.swap(i as usize, j as usize);
    }

    /// One proposed move; returns whether it was accepted.
    pub fn step(&mut self) -> bool {
        let m = self.m;
        let i = self.core.propose(self.n);
        // (No random draw when flips are off: runs without them are as before.)
        let flip = self.core.params.moves.flip;
        if flip > 0.0 && m >= 2 && self.core.rng.unit() < flip {
            return self.step_flip(i);
        }
        let a = 1 + self.core.rng.below(m as u64) as u32;
        let j = self.partner(i, a);
        self.core.moves += 1;
        let (mut before, mut after) = (std::mem::take(&mut self.before), std::mem::take(&mut self.after));
        before.clear();
        after.clear();
        // The pair (i, j) keeps its distance: it is left out of both sums. The move is evaluated
        // before it is made: the grid is only out of date for i and j, which the scans skip.
        let (yi, yj) = (self.y[i as usize], self.y[j as usize]);
        let e0 = self.scan_at(i, yi, i, j, &mut before);
        let bi = before.len();
        let e0 = e0 + self.scan_at(j, yj, i, j, &mut before);
        let e1 = self.scan_at(i, yj, i, j, &mut after);
        let ai = after.len();
        let e1 = e1 + self.scan_at(j, yi, i, j, &mut after);
        let delta = e1 - e0;
        let accept = metropolis(delta, self.core.cycle.temp, &mut self.core.rng);
        if accept {
            self.swap(i, j, a);
            self.core.accepted += 1;
            self.core.energy += delta;
            let cc = &mut self.core.conf.cc;
            for &z in &before {
                cc[z as usize] -= 1;
            }
            for &z in &after {
                cc[z as usize] += 1;
            }
            // The pair (i, j) itself is unchanged, so it stays in cc[i], cc[j] as it was.
            cc[i as usize] = cc[i as usize] - bi as u32 + ai as u32;
            cc[j as usize] = cc[j as usize] - (before.len() - bi) as u32 + (after.len() - ai) as u32;
            for &z in before.iter().chain(&after) {
                self.core.conf.touch(z);
            }
            self.core.conf.touch(i);
            self.core.conf.touch(j);
        }
        self.before = before;
        self.after = after;
        self.finish(accept)
    }

    /// After a move: record a net at the target, end the cycle when it is over.
    fn finish(&mut self, accept: bool) -> bool {
        if accept && self.core.energy == 0 {
            self.record();
        }
        if self.core.cycle.tick(self.core.params.schedule.cycle) {
            self.end_cycle();
        }
        accept
    }

    /// Flip digit d + 1 of y on the block of y values [base, base + L), L = 2^(m−d): the points
    /// of the block exchange its two halves, keeping their lower digits (an Owen scramble with one
    /// chosen bit; it keeps t = 0, see `search::flip`). Every table is rewritten for the moved
    /// points: the move maps the cells they hold, in every shape, onto themselves. O(L m).
    pub fn flip_y(&mut self, base: u32, l: u32) {
        let (m, half) = (self.m, l / 2);
        let qm = &self.q[m as usize];
        let mut block = std::mem::take(&mut self.block);
        block.clear();
        block.extend_from_slice(&qm[base as usize..(base + l) as usize]);
        for &x in &block {
            self.y[x as usize] ^= half;
        }
        for k in 1..=m {
            let t = &mut self.q[k as usize];
            for &x in &block {
                t[cell_id(x, self.y[x as usize], m, k) as usize] = x;
            }
        }
        self.block = block;
    }

    /// Σ w over the pairs with a point in the y block [base, base + L) (a pair inside it once).
    fn block_energy(&self, base: u32, l: u32, out: &mut Vec<(u32, u32)>) -> i64 {
        let shift = l.trailing_zeros();
        let prefix = base >> shift;
        let mut found = Vec::new();
        let mut e = 0i64;
        for &x in &self.q[self.m as usize][base as usize..(base + l) as usize] {
            found.clear();
            e += self.scan_with(x, self.y[x as usize], |z| z == x || (self.y[z as usize] >> shift == prefix && z < x), &mut found);
            out.extend(found.iter().map(|&z| (x, z)));
        }
        e
    }

    /// A nested digit flip of y at a level d ∈ 1..m (P(d) ∝ 2^d: every level gets the same time)
    /// on the block holding point i; returns whether it was accepted.
    fn step_flip(&mut self, i: u32) -> bool {
        let m = self.m;
        let r = 2 + self.core.rng.below((1u64 << m) - 2);
        let d = 63 - r.leading_zeros();
        let l = 1u32 << (m - d);
        let base = self.y[i as usize] & !(l - 1);
        self.core.moves += 1;
        let accept = annealing::try_involution(self, |c| &mut c.core, |c, out| c.block_energy(base, l, out), |c| c.flip_y(base, l));
        self.finish(accept)
    }

    fn end_cycle(&mut self) {
        if self.core.restore_due() {
            let y = self.best_y.clone();
            self.load(y);
        }
        self.core.cycle.improved = false;
    }

    /// Replace the current net (a (0,m,2)-net) and rebuild the tables for the current best target.
    fn load(&mut self, y: Vec<u32>) {
        let m = self.m;
        for k in 1..=m {
            let t = &mut self.q[k as usize];
            for (x, &v) in y.iter().enumerate() {
                t[cell_id(x as u32, v, m, k) as usize] = x as u32;
            }
        }
        self.y = y;
        self.set_target(self.core.best_d2 + 1);
    }

    /// E = 0: every pair is at d² ≥ D. Record the net and raise the target.
    fn record(&mut self) {
        let md = distance::min_distance2(&crate::net::permutation_points(&self.y), 2, self.m, true)
            .expect("a valid net");
        if self.core.offer(md) {
            self.best_y.clone_from(&self.y);
        }
        self.set_target(md.d2 + 1);
    }
}

annealing::anneal_chain!(Chain, best_y);

/// Independent chains from one start net; the best over chains.
pub type Annealer = annealing::Annealer<Chain>;
pub use super::annealing::Best;

impl Annealer {
    pub fn new(m: u32, y: Vec<u32>, seed: u64, chains: usize, params: Params) -> Result<Annealer> {
        Annealer::spawn(chains, seed, |s| Chain::new(m, y, s, params))
    }
}

/// Convenience: anneal from `y` for `moves` moves per chain.
pub fn anneal(m: u32, y: Vec<u32>, seed: u64, chains: usize, moves: u64, params: Params) -> Result<Best> {
    let mut a = Annealer::new(m, y, seed, chains, params)?;
    a.run(moves);
    Ok(a.best())
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::Rng;
    use crate::construct::{by_name, gk08::gk08_permutation, Net};
    use crate::quality::point_set_t;
    use proptest::prelude::*;

    fn start(name: &str, m: u32) -> Vec<u32> {
        match by_name(name, m, 2).unwrap() {
            Net::Permutation { y, .. } => y,
            Net::Digital(d) => {
                let p = d.points();
                let mut y = vec![0u32; 1 << m];
                for c in p.chunks_exact(2) {
                    y[c[0] as usize] = c[1];
                }
                y
            }
        }
    }

    fn t_of(y: &[u32], m: u32) -> u32 {
        point_set_t(&crate::net::permutation_points(y), 2, m).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Every single move (accepted or not, any level) keeps t = 0, and the partner relation is
        /// symmetric.
        #[test]
        fn moves_keep_t0(m in 2u32..=8, seed in any::<u64>(), gk in any::<bool>()) {
            let mut c = Chain::new(m, start(if gk { "gk08" } else { "new" }, m), seed, Params::default()).unwrap();
            let mut rng = Rng::new(seed ^ 7);
            for _ in 0..40 {
                let i = rng.below(c.n as u64) as u32;
                let a = 1 + rng.below(m as u64) as u32;
                let j = c.partner(i, a);
                prop_assert_ne!(i, j);
                prop_assert_eq!(c.partner(j, a), i);
                c.swap(i, j, a);
                prop_assert_eq!(t_of(&c.y, m), 0);
                prop_assert_eq!(c.partner(i, a), j);
            }
            // The cell tables stay exact.
            let fresh = Chain::new(m, c.y.clone(), 0, Params::default()).unwrap();
            prop_assert_eq!(&fresh.q, &c.q);
        }

        /// After random annealing steps the incremental energy, the per-point counts and the
        /// conflict set equal a recomputation from scratch, and the chain's best is exact.
        #[test]
        fn incremental_matches_scratch(m in 2u32..=9, seed in any::<u64>(), linear in any::<bool>(), steps in 1usize..400,
                                       flip in prop_oneof![Just(0.0), Just(0.3), Just(1.0)]) {
            let params = Params {
                penalty: if linear { Penalty::Linear } else { Penalty::Count },
                schedule: Schedule { t_hi: if linear { 0.05 } else { 1.5 }, t_lo: 0.01, cycle: 97, focus: 0.7 },
                restore: 0.5,
                moves: Moves { flip },
            };
            let mut c = Chain::new(m, gk08_permutation(m), seed, params).unwrap();
            for _ in 0..steps {
                c.step();
                prop_assert_eq!(t_of(&c.y, m), 0);
            }
            let points = |y: &[u32]| crate::net::permutation_points(y);
            annealing::check_books(&c.core, &points(&c.y), &points(&c.best_y), 2, m)?;
            prop_assert_eq!(t_of(&c.best_y, m), 0);
            // The cell tables stay exact through swaps and flips.
            let fresh = Chain::new(m, c.y.clone(), 0, Params::default()).unwrap();
            prop_assert_eq!(&fresh.q, &c.q);
        }

        /// A flip of y keeps t = 0, moves exactly the L points of its block, and undoes itself.
        #[test]
        fn flips_keep_t0(m in 2u32..=8, seed in any::<u64>()) {
            let mut c = Chain::new(m, gk08_permutation(m), seed, Params::default()).unwrap();
            let mut rng = Rng::new(seed ^ 5);
            for _ in 0..30 {
                let d = 1 + rng.below(m as u64 - 1) as u32;
                let l = 1u32 << (m - d);
                let base = (rng.below(1 << m) as u32) & !(l - 1);
                let old = c.y.clone();
                c.flip_y(base, l);
                prop_assert_eq!(t_of(&c.y, m), 0);
                prop_assert_eq!(old.iter().zip(&c.y).filter(|(a, b)| a != b).count() as u32, l);
                let mut again = c.clone();
                again.flip_y(base, l);
                prop_assert_eq!(&again.y, &old);
            }
        }
    }

    #[test]
    fn min_distance_from_incremental_state() {
        // The energy with w = 1 at target d2 + 1 is the number of pairs at the minimum distance.
        for m in 4..=12 {
            for name in ["gk08", "new"] {
                let y = start(name, m);
                let md = distance::min_distance2(&crate::net::permutation_points(&y), 2, m, true).unwrap();
                let c = Chain::new(m, y, 1, Params::default()).unwrap();
                assert_eq!(c.core.energy as u64, md.count, "m={m} {name}");
                assert_eq!((c.core.best_d2, c.core.best_count), (md.d2, md.count));
            }
        }
    }

    #[test]
    fn deterministic_for_a_seed_and_any_thread_count() {
        let y = start("new", 8);
        let make = |seed| Annealer::new(8, y.clone(), seed, 3, Params::default().with_cycle(5000)).unwrap();
        let best = annealing::check_deterministic(make, 20_000, 10_000, |c| c.y().to_vec());
        assert_eq!(t_of(&best.net, 8), 0);
    }

    #[test]
    fn improves_small_nets() {
        // m = 5: from the paper's matrix net (d2 = 29) to 32, the maximum over all (0,5,2)-nets.
        let b = anneal(5, start("new", 5), 1, 2, 300_000, Params::default().with_cycle(100_000)).unwrap();
        assert_eq!(b.d2, 32);
        assert_eq!(t_of(&b.net, 5), 0);
        // m = 8: from Part II's net (d2 = 185) past the paper's matrix net (208).
        let b = anneal(8, gk08_permutation(8), 1, 2, 300_000, Params::default()).unwrap();
        assert!(b.d2 > 208, "d2 = {}", b.d2);
        assert_eq!(t_of(&b.net, 8), 0);
    }

    #[test]
    fn rejects_non_nets() {
        let mut y: Vec<u32> = (0..16).collect();
        assert!(Chain::new(4, y.clone(), 0, Params::default()).is_err());
        y.swap(0, 1);
        assert!(check_net(&y, 4).is_err());
        assert!(check_net(&gk08_permutation(6), 6).is_ok());
    }
}
