//! Simulated annealing over (0,m,s)-nets (s = 2 or 3) with nested digit flips, moves that keep
//! t = 0 in any dimension, maximising the squared toroidal minimum distance d2.
//!
//! # The move: a nested digit flip (an Owen scramble with one chosen bit)
//!
//! For a coordinate c, a level d ∈ 1..m and a d-digit prefix P, every point whose coordinate c
//! starts with P gets digit d + 1 of that coordinate flipped: on the block of L = 2^(m−d) values
//! [P·L, (P+1)·L) the two halves are exchanged, each point keeping its lower digits.
//!
//! **Proof that the move keeps t.** The map f on the values of coordinate c is a bijection of
//! 0..2^m that sends every dyadic interval [Q·2^j, (Q+1)·2^j) onto a dyadic interval of the same
//! length: if the interval is inside the block and shorter than it, f shifts it by ±L/2; if it
//! contains the block or is disjoint from it, f maps it onto itself. An elementary interval is a
//! product of dyadic intervals, so f (acting on coordinate c only) maps every elementary interval
//! onto an elementary interval of the same shape, and the points in it onto the points in the
//! image: every elementary interval holds as many points after the move as its preimage did
//! before. So a (t,m,s)-net stays a (t,m,s)-net. (Level d = 0 is a torus translation by n/2: it
//! keeps every distance and is never proposed.) The move is its own inverse.
//!
//! # Bookkeeping
//!
//! `inv[c][v]` is the point whose coordinate c equals v (a coordinate of a (0,m,s)-net is a
//! permutation), so the L points of a block are `inv[c][P·L .. (P+1)·L]`, a contiguous slice that
//! the move only permutes. The neighbour grid is one elementary-interval shape with digits split
//! as evenly as possible over the s axes (sum m): in a (0,m,s)-net each of its 2^m cells holds
//! exactly one point, so it is a flat table `cell → point`. A move maps the cells held by the
//! block's points onto themselves (the proof above), so rewriting the moved points' entries keeps
//! the table exact.
//!
//! # Objective and incremental evaluation
//!
//! As in `anneal`: for a target D (best d2 + 1) the energy is Σ w(d²) over unordered pairs at
//! d² < D (`Penalty` of `anneal`). The change of a move is the change of the pairs with at least one
//! moved point: they are summed over the moved points' neighbours (a pair of two moved points once)
//! before the move and after it; a rejected move is undone by making it again. Cost O(L) per move;
//! the level d is drawn with probability ∝ 2^(bias·d), so bias = 1 spends the same time on every
//! level. E = 0 means d2 ≥ D: the exact d2 is recomputed with `distance::min_distance2`, recorded,
//! and D is raised to d2 + 1.
//!
//! # Determinism
//!
//! Each chain has its own xoshiro256++ stream seeded from (seed, chain index) and runs a given
//! number of moves; chains never interact; the best is the largest d2, then fewest pairs at it,
//! then the lowest chain index. The result depends on (start, seed, chains, parameters, moves),
//! never on the number of threads.

use super::annealing::{self, Core};
use crate::quality::every_interval_holds;
use crate::{bail, distance, isqrt, Result};

pub use super::annealing::{Penalty, Schedule};

/// The parameters of this annealer's own moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moves {
    /// Level d is drawn with probability ∝ 2^(bias·d) (a move at level d moves 2^(m−d) points).
    pub bias: f64,
    /// Aim above the best: target D = d2 + 1 + ⌊gap·d2⌋, so that fewer O(n) rebuilds follow small
    /// gains (large m); after a cycle without a new best the chain falls back to D = d2 + 1 until the next one.
    pub gap: f64,
}

/// Annealing parameters (per chain).
pub type Params = annealing::Params<Moves>;

impl Default for Params {
    fn default() -> Self {
        Params::new(Schedule { t_hi: 0.01, t_lo: 0.0002, cycle: 200_000, focus: 0.9 }, Moves { bias: 1.0, gap: 0.0 })
    }
}

/// Whether `points` (row-major, 2^m rows of s integers < 2^m) form a (0,m,s)-net, by counting
/// every elementary interval of volume 2^−m.
pub fn check_net(points: &[u32], s: usize, m: u32) -> Result<()> {
    if !(2..=3).contains(&s) {
        bail!("nested digit flips are implemented for s = 2 and 3, got s = {s}");
    }
    if !(2..=24).contains(&m) {
        bail!("annealing needs 2 ≤ m ≤ 24, got m = {m}");
    }
    if points.len() != s << m {
        bail!("a (0,{m},{s})-net has {} coordinates, got {}", s << m, points.len());
    }
    if let Some(&v) = points.iter().find(|&&v| v >> m != 0) {
        bail!("coordinate {v} is off the 2^{m} grid");
    }
    if !every_interval_holds(points, s, m, m) {
        bail!("the points are not a (0,{m},{s})-net: an elementary interval of volume 2^-{m} does not hold exactly one point");
    }
    Ok(())
}

/// One annealing chain: the net, its tables, the energy bookkeeping and its best net.
#[derive(Clone, Debug)]
pub struct Chain {
    pub m: u32,
    pub s: usize,
    n: u32,
    /// Row-major coordinates of the n points.
    pts: Vec<u32>,
    /// inv[c][v] = the point whose coordinate c is v.
    inv: Vec<Vec<u32>>,
    /// Digits per axis of the grid shape (sum m), the cell width bits m − digits, and the table.
    digits: [u32; 3],
    table: Vec<u32>,
    /// The target, energy, conflict set, generator, counters, cycle and best (d2, pairs at d2).
    pub core: Core<Moves>,
    /// Cumulative probabilities of the levels 1..m−1.
    level_cdf: Vec<f64>,
    /// Points moved by the proposed moves (the cost measure).
    pub moved: u64,
    /// Whether the target is aimed `gap` above the best (see `Params::gap`).
    gap_on: bool,
    pub best_pts: Vec<u32>,
}

impl Chain {
    /// A chain started from the (0,m,s)-net `points` (row-major), seeded.
    pub fn new(m: u32, s: usize, points: Vec<u32>, seed: u64, params: Params) -> Result<Chain> {
        check_net(&points, s, m)?;
        params.check()?;
        if !(params.moves.bias.is_finite() && (0.0..1.0).contains(&params.moves.gap)) {
            bail!("bias must be finite and gap in [0, 1)");
        }
        let n = 1u32 << m;
        let mut digits = [0u32; 3];
        for (a, d) in digits.iter_mut().enumerate().take(s) {
            // m split as evenly as possible, the larger parts last.
            *d = m / s as u32 + u32::from((a as u32) >= s as u32 - m % s as u32);
        }
        let mut inv = vec![vec![0u32; n as usize]; s];
        for (i, p) in points.chunks_exact(s).enumerate() {
            for c in 0..s {
                inv[c][p[c] as usize] = i as u32;
            }
        }
        let w: Vec<f64> = (1..m).map(|d| (params.moves.bias * d as f64).exp2()).collect();
        let total: f64 = w.iter().sum();
        let mut acc = 0.0;
        let level_cdf = w.iter().map(|x| {
            acc += x / total;
            acc
        }).collect();
        let md = distance::min_distance2(&points, s, m, true)?;
        let mut c = Chain {
            m,
            s,
            n,
            best_pts: points.clone(),
            pts: points,
            inv,
            digits,
            table: vec![0; n as usize],
            core: Core::new(n as usize, seed, params, md.d2, md.count),
            level_cdf,
            moved: 0,
            gap_on: true,
        };
        for i in 0..n {
            let id = c.cell(i);
            c.table[id] = i;
        }
        c.set_target(c.next_target(md.d2));
        Ok(c)
    }

    /// The current points (row-major).
    pub fn points(&self) -> &[u32] {
        &self.pts
    }

    #[inline]
    fn coord(&self, i: u32, c: usize) -> u32 {
        self.pts[i as usize * self.s + c]
    }

    /// The grid cell of point i.
    #[inline]
    fn cell(&self, i: u32) -> usize {
        let mut id = 0usize;
        for c in 0..self.s {
            let d = self.digits[c];
            id = (id << d) | (self.coord(i, c) >> (self.m - d)) as usize;
        }
        id
    }

    /// Set the target D and rebuild the energy, the counts and the conflict set: O(n).
    fn set_target(&mut self, d: u64) {
        self.core.target = d;
        self.core.reach = isqrt(d.saturating_sub(1));
        self.core.conf.clear();
        self.core.conf.cc.iter_mut().for_each(|c| *c = 0);
        let mut pairs = std::mem::take(&mut self.core.before);
        pairs.clear();
        let mut e = 0i64;
        for i in 0..self.n {
            // Each pair once: from its smaller point.
            e += self.scan(i, |z| z > i, &mut pairs);
        }
        for &(a, b) in &pairs {
            self.core.conf.cc[a as usize] += 1;
            self.core.conf.cc[b as usize] += 1;
        }
        for i in 0..self.n {
            if self.core.conf.cc[i as usize] > 0 {
                self.core.conf.insert(i);
            }
        }
        pairs.clear();
        self.core.before = pairs;
        self.core.energy = e;
    }

    /// Σ w over the neighbours z of point i at d² < D for which `take(z)`; pushes the pairs (i, z).
    fn scan(&self, i: u32, take: impl Fn(u32) -> bool, out: &mut Vec<(u32, u32)>) -> i64 {
        let (m, s, n) = (self.m, self.s, self.n as u64);
        let r = self.core.reach as i64;
        let mut lo = [0i64; 3];
        let mut cnt = [1i64; 3];
        let p = &self.pts[i as usize * s..i as usize * s + s];
        for c in 0..s {
            let (wb, cells) = (m - self.digits[c], 1i64 << self.digits[c]);
            let l = (p[c] as i64 - r) >> wb;
            let h = (p[c] as i64 + r) >> wb;
            if h - l + 1 >= cells {
                lo[c] = 0;
                cnt[c] = cells;
            } else {
                lo[c] = l;
                cnt[c] = h - l + 1;
            }
        }
        let mask = |c: usize, v: i64| (v.rem_euclid(1i64 << self.digits[c])) as usize;
        let (d1, d2) = (self.digits[1], if s == 3 { self.digits[2] } else { 0 });
        let mut sum = 0i64;
        for a in lo[0]..lo[0] + cnt[0] {
            let ia = mask(0, a) << (d1 + d2);
            for b in lo[1]..lo[1] + cnt[1] {
                let ib = ia | (mask(1, b) << d2);
                for cz in lo[2]..lo[2] + cnt[2] {
                    let id = if s == 3 { ib | mask(2, cz) } else { ib };
                    let z = self.table[id];
                    if z == i || !take(z) {
                        continue;
                    }
                    let q = &self.pts[z as usize * s..z as usize * s + s];
                    let mut d2sum = 0u64;
                    let mut far = false;
                    for c in 0..s {
                        let d = (p[c] as u64).abs_diff(q[c] as u64);
                        let d = d.min(n - d);
                        if d > r as u64 {
                            far = true;
                            break;
                        }
                        d2sum += d * d;
                    }
                    if !far && d2sum < self.core.target {
                        sum += self.core.weight(d2sum);
                        out.push((i, z));
                    }
                }
            }
        }
        sum
    }

    /// Σ w over the pairs with at least one point in the block [base, base + L) of coordinate c.
    fn block_energy(&self, c: usize, base: u32, l: u32, out: &mut Vec<(u32, u32)>) -> i64 {
        let shift = l.trailing_zeros();
        let prefix = base >> shift;
        let mut e = 0i64;
        for &i in &self.inv[c][base as usize..(base + l) as usize] {
            // A pair of two moved points is counted from its smaller point only.
            e += self.scan(i, |z| (self.coord(z, c) >> shift) != prefix || z > i, out);
        }
        e
    }

    /// Flip digit d + 1 of coordinate c on the block [base, base + L), L = 2^(m−d).
    pub fn flip(&mut self, c: usize, base: u32, l: u32) {
        let half = l / 2;
        let s = self.s;
        for v in base..base + half {
            let (i, j) = (self.inv[c][v as usize], self.inv[c][(v + half) as usize]);
            self.inv[c].swap(v as usize, (v + half) as usize);
            self.pts[i as usize * s + c] = v + half;
            self.pts[j as usize * s + c] = v;
        }
        for k in base..base + l {
            let i = self.inv[c][k as usize];
            let id = self.cell(i);
            self.table[id] = i;
        }
    }

    fn level(&mut self) -> u32 {
        let u = self.core.rng.unit();
        1 + self.level_cdf.iter().position(|&f| u < f).unwrap_or(self.level_cdf.len() - 1) as u32
    }

    /// One proposed move; returns whether it was accepted.
    pub fn step(&mut self) -> bool {
        let i = self.core.propose(self.n);
        let c = self.core.rng.below(self.s as u64) as usize;
        let d = self.level();
        let l = 1u32 << (self.m - d);
        let base = self.coord(i, c) & !(l - 1);
        self.core.moves += 1;
        self.moved += l as u64;
        let accept = annealing::try_involution(self, |ch| &mut ch.core, |ch, out| ch.block_energy(c, base, l, out), |ch| ch.flip(c, base, l));
        if accept && self.core.energy == 0 {
            self.record();
        }
        if self.core.cycle.tick(self.core.params.schedule.cycle) {
            self.end_cycle();
        }
        accept
    }

    /// The target after a net with minimum distance d2.
    fn next_target(&self, d2: u64) -> u64 {
        d2 + 1 + if self.gap_on { (self.core.params.moves.gap * d2 as f64) as u64 } else { 0 }
    }

    fn end_cycle(&mut self) {
        if !self.core.cycle.improved && self.gap_on && self.core.params.moves.gap > 0.0 {
            // No new best at the raised target: aim at best + 1 (and record the net if it is there).
            self.gap_on = false;
            self.set_target(self.core.best_d2 + 1);
            if self.core.energy == 0 {
                self.record();
            }
        }
        if self.core.restore_due() {
            let p = self.best_pts.clone();
            self.load(p);
        }
        self.core.cycle.improved = false;
    }

    /// Replace the current net and rebuild every table for the current best target.
    fn load(&mut self, points: Vec<u32>) {
        self.pts = points;
        for i in 0..self.n {
            for c in 0..self.s {
                let v = self.coord(i, c);
                self.inv[c][v as usize] = i;
            }
            let id = self.cell(i);
            self.table[id] = i;
        }
        self.set_target(self.core.best_d2 + 1);
    }

    /// E = 0: every pair is at d² ≥ D. Record the net and raise the target.
    fn record(&mut self) {
        let md = distance::min_distance2(&self.pts, self.s, self.m, true).expect("a valid net");
        let raised = md.d2 > self.core.best_d2;
        if self.core.offer(md) {
            // A larger d2 aims `gap` above it again.
            self.gap_on |= raised;
            self.best_pts.clone_from(&self.pts);
        }
        self.set_target(self.next_target(md.d2));
    }
}

annealing::anneal_chain!(Chain, best_pts);

/// Independent chains from one start net; the best over chains.
pub type Annealer = annealing::Annealer<Chain>;
pub use super::annealing::Best;

impl Annealer {
    pub fn new(m: u32, s: usize, points: Vec<u32>, seed: u64, chains: usize, params: Params) -> Result<Annealer> {
        Annealer::spawn(chains, seed, |sd| Chain::new(m, s, points, sd, params))
    }

    /// Points moved over all chains.
    pub fn moved(&self) -> u64 {
        self.chains.iter().map(|c| c.moved).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::gk08::{gk08_3d_matrices, gk08_permutation};
    use crate::net::DigitalNet;
    use crate::quality::point_set_t;
    use proptest::prelude::*;
    use crate::bits::Rng;

    fn start(m: u32, s: usize) -> Vec<u32> {
        if s == 3 {
            DigitalNet::new(m, gk08_3d_matrices(m).to_vec()).unwrap().points()
        } else {
            crate::net::permutation_points(&gk08_permutation(m))
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Every flip keeps t = 0 (counted over every elementary interval), is an involution, and
        /// keeps the cell table and the inverse tables exact.
        #[test]
        fn flips_keep_t0(m in 2u32..=7, three in any::<bool>(), seed in any::<u64>()) {
            let s = if three { 3 } else { 2 };
            let mut c = Chain::new(m, s, start(m, s), seed, Params::default()).unwrap();
            let mut rng = Rng::new(seed ^ 11);
            for _ in 0..30 {
                let ax = rng.below(s as u64) as usize;
                let d = rng.below(m as u64) as u32;
                let l = 1u32 << (m - d);
                let base = (rng.below(1 << m) as u32) & !(l - 1);
                let old = c.pts.clone();
                c.flip(ax, base, l);
                prop_assert_eq!(point_set_t(&c.pts, s, m).unwrap(), 0);
                let moved = (0..c.n as usize).filter(|&i| old[i * s..i * s + s] != c.pts[i * s..i * s + s]).count();
                prop_assert_eq!(moved as u32, l);
                let mut again = c.clone();
                again.flip(ax, base, l);
                prop_assert_eq!(&again.pts, &old);
            }
            let fresh = Chain::new(m, s, c.pts.clone(), 0, Params::default()).unwrap();
            prop_assert_eq!(&fresh.table, &c.table);
            prop_assert_eq!(&fresh.inv, &c.inv);
        }

        /// After random annealing steps the incremental energy, counts and conflict set equal a
        /// brute-force recomputation, and the chain's best net has the recorded exact d2 and t = 0.
        #[test]
        fn incremental_matches_brute_force(m in 2u32..=8, three in any::<bool>(), seed in any::<u64>(),
                                           linear in any::<bool>(), steps in 1usize..300,
                                           gap in prop_oneof![Just(0.0), Just(0.05)]) {
            let s = if three { 3 } else { 2 };
            let params = Params {
                penalty: if linear { Penalty::Linear } else { Penalty::Count },
                schedule: Schedule { t_hi: if linear { 0.05 } else { 1.5 }, t_lo: 0.01, cycle: 53, focus: 0.7 },
                restore: 0.5,
                moves: Moves { bias: 0.5, gap },
            };
            let mut c = Chain::new(m, s, start(m, s), seed, params).unwrap();
            for _ in 0..steps {
                c.step();
            }
            prop_assert_eq!(point_set_t(&c.pts, s, m).unwrap(), 0);
            annealing::check_books(&c.core, &c.pts, &c.best_pts, s, m)?;
            prop_assert_eq!(point_set_t(&c.best_pts, s, m).unwrap(), 0);
        }
    }

    #[test]
    fn energy_at_start_counts_the_closest_pairs() {
        // With w = 1 and target d2 + 1 the energy is the number of pairs at the minimum distance.
        for m in 3..=10 {
            for s in [2, 3] {
                let p = start(m, s);
                let md = distance::min_distance2_brute(&p, s, m, true);
                let c = Chain::new(m, s, p, 1, Params { penalty: Penalty::Count, ..Params::default() }).unwrap();
                assert_eq!(c.core.energy as u64, md.count, "m={m} s={s}");
            }
        }
    }

    #[test]
    fn deterministic_for_a_seed_and_any_thread_count() {
        let p = start(8, 3);
        let make = |seed| Annealer::new(8, 3, p.clone(), seed, 3, Params::default().with_cycle(3000)).unwrap();
        let best = annealing::check_deterministic(make, 5_000, 3_000, |c| c.points().to_vec());
        assert_eq!(point_set_t(&best.net, 3, 8).unwrap(), 0);
    }

    #[test]
    fn improves_part_two_3d_net() {
        // Part II's (0,6,3)-net has d2 = 48; flips alone raise it.
        let mut a = Annealer::new(6, 3, start(6, 3), 1, 1, Params::default()).unwrap();
        a.run(100_000);
        let b = a.best();
        assert!(b.d2 > 48, "d2 = {}", b.d2);
        assert_eq!(point_set_t(&b.net, 3, 6).unwrap(), 0);
        assert_eq!(distance::min_distance2_brute(&b.net, 3, 6, true).d2, b.d2);
    }

    #[test]
    fn rejects_non_nets() {
        let mut p = start(5, 3);
        p[1] ^= 1;
        assert!(Chain::new(5, 3, p, 0, Params::default()).is_err());
        assert!(Chain::new(5, 4, vec![0; 128], 0, Params::default()).is_err());
        assert!(Chain::new(5, 3, vec![0; 10], 0, Params::default()).is_err());
    }
}
