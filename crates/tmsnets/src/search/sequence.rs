//! Simulated annealing of progressive (0,2)-sequences in base 2: nested digit flips keep every
//! aligned block a net, and one energy covers every power-of-two prefix at once.
//!
//! # Representation
//!
//! A sequence is N = 2^M points (1 ≤ M ≤ 20) with 32-bit coordinates (value · 2^-32 in [0,1)). It
//! is a (0,2)-sequence when every aligned block of 2^k consecutive points (every k ≤ M, every
//! block) is a (0,k,2)-net: each elementary interval of volume 2^-k holds exactly one of them.
//! Prefix level k is the first 2^k points; its quality is s_k = d2_k · 2^k, with d2_k the squared
//! toroidal minimum distance on the 2^32 grid, so that r_k = s_k · 2^-64 · √3/2 (1 for the
//! hexagonal packing).
//!
//! # The move: a nested digit flip
//!
//! A flip at (coordinate c, depth d, point i) toggles digit d+1 (bit 31 − d) of coordinate c of
//! every point whose coordinate c shares its d leading digits with point i's. Per coordinate this
//! is a bijection of [0,1) that maps every dyadic interval onto a dyadic interval of the same
//! length (it exchanges the two halves of one dyadic interval), so every elementary interval (a
//! product of dyadic intervals) is mapped onto an elementary interval of the same shape, and a
//! point set that was a net is still one: every block of every level stays a net, whatever the
//! flips. The flips generate exactly the Owen scrambles of the start; composed with the start
//! (Sobol' at 32 bits, itself Owen-scrambled from the seed) they reach every Owen scramble of it.
//! Since the full set is a (0,M,2)-net, the M leading digits of each coordinate are a
//! permutation: a flip at depth d < M moves 2^(M−d) points (2^(k−d) of prefix level k ≥ d), one
//! at depth d ≥ M moves its point only, inside its own cell of the full net.
//!
//! # Energy
//!
//! A common target S: level k is satisfied when s_k ≥ S, i.e. when no pair of its points is at
//! d² < T_k = ⌈S / 2^k⌉. The energy is Σ_k Σ w over the pairs of level k closer than T_k, with
//! the normalised quadratic weight w = 1 + ⌊W·((T_k − d²)/T_k)²⌋ (so levels of every size weigh
//! alike). E = 0 means min_k s_k ≥ S: the state is measured exactly (every s_k by
//! `distance::min_distance2`), kept if it beats the best (the sorted vector of s_k compared
//! lexicographically: the smallest r_k first, then the next), and S is raised to
//! min_k s_k · (1 + 1/1024) + 1.
//!
//! Neighbours: level k keeps a grid of the elementary intervals of shape (⌊k/2⌋, k − ⌊k/2⌋) of
//! its 2^k points, which hold exactly one point each (the level is a net) and stay exact under
//! every flip. A moved set is evaluated by scanning each moved point's neighbours at every level
//! it belongs to before and after the flip (pairs of two moved points counted once).
//!
//! # Determinism and checkpoints
//!
//! Each set is one chain with its own xoshiro256++ stream; chains run in parallel and never
//! interact, so a result depends only on (M, seed, parameters, moves), not on threads or on how
//! the run is cut into slices. `Chain::save` writes everything a chain's future depends on
//! (points, rng, counters, target, best, the order of the conflict list); `Chain::restore`
//! rebuilds the rest, so a resumed run repeats the uninterrupted one move for move.

use super::annealing::{metropolis, Conflicts, Schedule};
use crate::bits::Rng;
use crate::{bail, distance, isqrt, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// The largest M handled (2^M points).
pub const MAX_M: u32 = 20;

/// The version word of `Chain::save` (2: with the floor; 3: with the held levels and every level's floor).
const VERSION: u64 = 0x5345_514F_5054_0003;

/// Weight scale W of one pair at the target's full depth.
const W: f64 = 10_000.0;

/// Annealing parameters (per chain).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Temperatures in units of W, the cycle and the focus on points in conflict.
    pub schedule: Schedule,
    /// Flips go down to depth M + deep − 1 (capped at 31).
    pub deep: u32,
    /// Depths below M − coarse are proposed with probability halving per level (they move many
    /// points: the expected cost per depth stays bounded).
    pub coarse: u32,
    /// The first prefix level in the energy and the objective (1: all of them).
    pub from: u32,
    /// Growth: if > 0, the energy starts with the levels up to max(from, 2) and level K joins after
    /// grow · (2^K − 2^K0) moves (each level gets a budget in proportion to its size); 0: all at once.
    pub grow: u64,
    /// Aim the depth at the moved point: depths ⌊L/2⌋ − 1 .. L + deep − 3 for a point first in level L,
    /// those below M − 8 (which move more than 256 points) ever more rarely. Off: one depth law for all.
    pub aim: bool,
    /// A floor on the full set: s_M is kept at least this (0: none). Level M's target is max(S, floor),
    /// and a state is kept as best only if it meets the floor (then by the smallest s_k, ...): for a
    /// sequence whose full set must stay a good fixed-size net while its prefixes are improved.
    /// A floor turns the growth off.
    pub floor: u128,
    /// Hold the first `hold` levels: each level k ≤ hold keeps s_k at least the start's (a floor per
    /// level, as `floor` is for the full set), so a good short sequence stays the prefix while the
    /// levels above it are annealed. Held levels are in the energy from the start (0: none).
    pub hold: u32,
    /// A floor per level: keep[k − 1] is the least s_k level k keeps (merged with the held levels'
    /// and the full set's; missing or 0: none). Floors below the start's leave the prefix room to
    /// move, which a held annealed prefix lacks: its next levels have nowhere to go.
    pub keep: Vec<u128>,
}

impl Default for Params {
    fn default() -> Self {
        Params { schedule: Schedule { t_hi: 0.01, t_lo: 0.0003, cycle: 2_000_000, focus: 0.9 }, deep: 8, coarse: 6, from: 1, grow: 0, aim: false, floor: 0, hold: 0, keep: Vec::new() }
    }
}

/// Sobol's (0,2)-sequence at 32 bits: x = bit-reversed index, y = Pascal matrix times index.
pub fn sobol02(m: u32) -> Vec<[u32; 2]> {
    let col = |j: u32| -> u32 { (0..=j).filter(|&r| r & j == r).fold(0u32, |a, r| a | 1 << (31 - r)) };
    let cols: Vec<u32> = (0..32).map(col).collect();
    (0..1u32 << m)
        .map(|i| {
            let y = (0..32).filter(|&j| i >> j & 1 == 1).fold(0u32, |a, j| a ^ cols[j as usize]);
            [i.reverse_bits(), y]
        })
        .collect()
}

/// A nested uniform (Owen) scramble of all 32 digits of both coordinates, seeded: digit d+1 of a
/// coordinate is flipped by a hash of (seed, coordinate, d, its d leading digits).
pub fn owen32(points: &mut [[u32; 2]], seed: u64) {
    owen_leading(points, seed, 32)
}

/// The seeded flip (0 or 1) of digit d+1 of coordinate c at the node of the d leading digits `prefix`.
#[inline]
fn owen_flip(seed: u64, c: usize, d: u32, prefix: u32) -> u32 {
    use crate::randomize::splitmix64;
    let h = splitmix64(seed ^ splitmix64(((c as u64) << 40 | (d as u64) << 33) ^ (prefix as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
    (h & 1) as u32
}

/// The d leading digits of v (0 for d = 0).
#[inline]
fn leading(v: u32, d: u32) -> u32 {
    if d == 0 {
        0
    } else {
        v >> (32 - d)
    }
}

/// The same scramble of the `depth` leading digits only (the finer digits are kept).
pub fn owen_leading(points: &mut [[u32; 2]], seed: u64, depth: u32) {
    for p in points.iter_mut() {
        for (c, v) in p.iter_mut().enumerate() {
            let orig = *v;
            let mut out = orig;
            for d in 0..depth.min(32) {
                out ^= owen_flip(seed, c, d, leading(orig, d)) << (31 - d);
            }
            *v = out;
        }
    }
}

/// The same points, relabelled the way Sobol' labels its own: level by level, the new point that
/// shares its L−1 leading x digits with label j < 2^(L−1) becomes label j + 2^(L−1) (as in Sobol',
/// whose x is the bit-reversed index). Every prefix of 2^k points keeps its points; only the order
/// inside the second half of each prefix changes. The input must be a (0,2)-sequence (checked by the
/// callers): then both halves of every prefix are nets, so each x-strip of width 2^-(L−1) holds one
/// point of each half.
fn sobol_labels(points: &[[u32; 2]]) -> Vec<[u32; 2]> {
    let n = points.len();
    assert!(n.is_power_of_two(), "a checked sequence of 2^k points");
    let mut out: Vec<[u32; 2]> = points[..n.min(2)].to_vec();
    let mut label = vec![0u32; (n / 2).max(1)];
    for l in 2..=n.trailing_zeros() {
        let (h, shift) = (1usize << (l - 1), 33 - l);
        for (j, p) in out.iter().enumerate() {
            label[(p[0] >> shift) as usize] = j as u32;
        }
        let mut new = vec![[0u32; 2]; h];
        for p in &points[h..2 * h] {
            new[label[(p[0] >> shift) as usize] as usize] = *p;
        }
        out.extend(new);
    }
    out
}

/// A (0,2)-sequence of 2^m points whose first 2^k points are those of `prefix`, a (0,2)-sequence of
/// 2^k ≤ 2^m points, put in Sobol's labelling by [`sobol_labels`] (which keeps every prefix's points).
/// In that labelling every sequence we have met is an Owen scramble of Sobol's first points, and the
/// prefix fixes the flip of every node of the two digit trees that holds one of its points (flip =
/// Sobol' digit XOR the prefix's digit); nodes it does not reach get seeded random flips as in
/// `owen32`. So the result is an Owen scramble of Sobol's 2^m points, hence a (0,2)-sequence, and its
/// first 2^k points are the relabelled prefix. Errors when the prefix is not a sequence, or (never
/// seen) when the relabelled prefix is not such a scramble (two of its points disagree on a flip).
pub fn extend(prefix: &[[u32; 2]], m: u32, seed: u64) -> Result<Vec<[u32; 2]>> {
    use std::collections::HashMap;
    let n0 = prefix.len();
    if !(1..=MAX_M).contains(&m) || n0 == 0 || !n0.is_power_of_two() || n0 > 1 << m {
        bail!("extending needs a prefix of 2^k points, 1 ≤ 2^k ≤ 2^m, 1 ≤ m ≤ {MAX_M}; got {n0} points, m = {m}");
    }
    check_sequence(prefix)?;
    let prefix = &sobol_labels(prefix)[..];
    let orig = sobol02(m);
    let mut out = orig.clone();
    for c in 0..2 {
        // node (d, leading d digits of Sobol's coordinate) -> flip of digit d+1
        let mut known: HashMap<(u32, u32), u32> = HashMap::new();
        for (o, p) in orig.iter().zip(prefix) {
            for d in 0..32u32 {
                let key = (d, leading(o[c], d));
                let flip = ((o[c] ^ p[c]) >> (31 - d)) & 1;
                if *known.entry(key).or_insert(flip) != flip {
                    bail!("the start, in Sobol's labelling, is not an Owen scramble of Sobol' (0,2)-sequence: it cannot be extended");
                }
            }
        }
        for (o, v) in orig.iter().zip(out.iter_mut()).skip(n0) {
            let mut x = o[c];
            for d in 0..32u32 {
                let prefix = leading(o[c], d);
                let flip = known.get(&(d, prefix)).copied().unwrap_or_else(|| owen_flip(seed, c, d, prefix));
                x ^= flip << (31 - d);
            }
            v[c] = x;
        }
    }
    out[..n0].copy_from_slice(prefix);
    check_sequence(&out)?;
    Ok(out)
}

/// The smallest prefix level that point i belongs to (points 0 and 1 are level 1).
#[inline]
fn level_of(i: u32) -> u32 {
    (32 - i.leading_zeros()).max(1)
}

/// Squared toroidal distance on the 2^32 grid.
#[inline]
pub fn d2_torus(a: [u32; 2], b: [u32; 2]) -> u64 {
    let dx = a[0].wrapping_sub(b[0]);
    let dx = dx.min(dx.wrapping_neg()) as u64;
    let dy = a[1].wrapping_sub(b[1]);
    let dy = dy.min(dy.wrapping_neg()) as u64;
    dx * dx + dy * dy
}

/// Check the sequence property by counting: every aligned block of every level k ≤ M is a
/// (0,k,2)-net (one point per elementary interval of every shape). O(N M²).
pub fn check_sequence(points: &[[u32; 2]]) -> Result<()> {
    let n = points.len();
    if n == 0 || !n.is_power_of_two() {
        bail!("a sequence needs 2^M points, got {n}");
    }
    let m = n.trailing_zeros();
    let mut seen = vec![0u32; n];
    let mut stamp = 0u32;
    for k in 1..=m {
        for a in 0..=k {
            for block in points.chunks_exact(1 << k) {
                stamp += 1;
                for p in block {
                    let hx = if a == 0 { 0 } else { p[0] >> (32 - a) };
                    let hy = if a == k { 0 } else { p[1] >> (32 - (k - a)) };
                    let id = ((hx as usize) << (k - a)) | hy as usize;
                    if seen[id] == stamp {
                        bail!("not a (0,2)-sequence: a block of 2^{k} points has two in one elementary interval of shape ({a},{})", k - a);
                    }
                    seen[id] = stamp;
                }
            }
        }
    }
    Ok(())
}

/// s_k = d2_k · 2^k of every prefix level k = 1..=M (index k − 1), exact.
pub fn prefix_quality(points: &[[u32; 2]]) -> Vec<u128> {
    prefix_quality_upto(points, points.len().trailing_zeros())
}

/// s_k of the prefix levels k = 1..=to.
fn prefix_quality_upto(points: &[[u32; 2]], to: u32) -> Vec<u128> {
    let flat: Vec<u32> = points[..1 << to].iter().flat_map(|p| *p).collect();
    (1..=to)
        .map(|k| {
            let md = distance::min_distance2(&flat[..2 << k], 2, 32, true).expect("valid points");
            (md.d2 as u128) << k
        })
        .collect()
}

/// The target after a state whose smallest s_k is `s`: at least 1/1024 higher, so that the O(N)
/// re-measure and rebuild happen a few thousand times per run, not after every tiny gain.
fn next_target(s: u128) -> u128 {
    s + 1 + s / 1024
}

/// The sorted s vector: compare two states by their smallest s_k, then the next, ...
fn leximin(s: &[u128]) -> Vec<u128> {
    let mut v = s.to_vec();
    v.sort_unstable();
    v
}

/// One annealing chain over the Owen scrambles of one (0,2)-sequence.
#[derive(Clone, Debug)]
pub struct Chain {
    pub m: u32,
    pts: Vec<[u32; 2]>,
    /// order[c][v] = the point whose coordinate c has the M leading digits v.
    order: [Vec<u32>; 2],
    /// grid[k][cell] = the point of level k in that elementary interval of shape (a_k, k − a_k).
    grid: Vec<Vec<u32>>,
    /// The common target S and, per level k, T_k = ⌈S/2^k⌉ and ⌊√(T_k − 1)⌋.
    target: u128,
    tk: Vec<u64>,
    reach: Vec<u64>,
    energy: i64,
    /// Per point the number of pairs (over all levels) closer than their level's target, and the
    /// points in conflict.
    conf: Conflicts,
    rng: Rng,
    params: Params,
    /// floors[k − 1]: the least s_k a best state must have and level k's least target (the held
    /// levels' start values, the full set's `floor`; 0 elsewhere).
    floors: Vec<u128>,
    /// The last level in the energy now (see `Params::grow`).
    to: u32,
    /// Cumulative proposal weights of the depths 0..depths.
    depth_cdf: Vec<u64>,
    pub moves: u64,
    pub accepted: u64,
    phase: u64,
    temp: f64,
    /// Best state: its s vector (per level) and points.
    pub best_s: Vec<u128>,
    pub best_pts: Vec<[u32; 2]>,
    // Scratch: the moved points, a stamp per point marking them, pairs before / after.
    moved: Vec<u32>,
    stamp: Vec<u32>,
    stamp_id: u32,
    before: Vec<(u32, u32)>,
    after: Vec<(u32, u32)>,
}

#[inline]
fn shape(k: u32) -> u32 {
    k / 2
}

impl Chain {
    /// A chain from the (0,2)-sequence `pts` (2^M points), seeded. Errors if it is not one.
    pub fn new(pts: Vec<[u32; 2]>, seed: u64, params: Params) -> Result<Chain> {
        let n = pts.len();
        if n < 2 || !n.is_power_of_two() || n > 1 << MAX_M {
            bail!("a sequence needs 2^M points with 1 ≤ M ≤ {MAX_M}, got {n}");
        }
        params.schedule.check()?;
        check_sequence(&pts)?;
        let m = n.trailing_zeros();
        if !(1..=m).contains(&params.from) {
            bail!("the first level counted must be in 1..={m}, got {}", params.from);
        }
        if params.hold > m {
            bail!("the levels held must be at most {m}, got {}", params.hold);
        }
        let start_s = prefix_quality(&pts);
        if params.keep.len() > m as usize {
            bail!("floors are given for {} levels, but there are {m}", params.keep.len());
        }
        let mut floors: Vec<u128> = (1..=m).map(|k| if k <= params.hold { start_s[k as usize - 1] } else { 0 }).collect();
        floors[m as usize - 1] = floors[m as usize - 1].max(params.floor);
        for (f, &kf) in floors.iter_mut().zip(&params.keep) {
            *f = (*f).max(kf);
        }
        let mut c = Chain {
            to: m,
            depth_cdf: Vec::new(),
            m,
            order: [vec![0; n], vec![0; n]],
            grid: (0..=m).map(|k| vec![0u32; 1 << k]).collect(),
            target: 0,
            tk: vec![0; m as usize + 1],
            reach: vec![0; m as usize + 1],
            energy: 0,
            conf: Conflicts::new(n),
            rng: Rng::new(seed),
            params,
            floors,
            moves: 0,
            accepted: 0,
            phase: 0,
            temp: 0.0,
            best_s: start_s,
            best_pts: pts.clone(),
            pts,
            moved: Vec::new(),
            stamp: vec![0; n],
            stamp_id: 0,
            before: Vec::new(),
            after: Vec::new(),
        };
        c.set_stage();
        let s0 = *c.best_s[c.params.from as usize - 1..c.to as usize].iter().min().unwrap();
        c.set_target(next_target(s0));
        c.temp = c.temperature();
        Ok(c)
    }

    pub fn points(&self) -> &[[u32; 2]] {
        &self.pts
    }

    pub fn target(&self) -> u128 {
        self.target
    }

    pub fn energy(&self) -> i64 {
        self.energy
    }

    pub fn conflicted(&self) -> usize {
        self.conf.bad.len()
    }

    /// The current temperature (energy units).
    pub fn temperature(&self) -> f64 {
        self.params.schedule.at(self.phase & !255) * W
    }

    #[inline]
    fn cell(&self, k: u32, p: [u32; 2]) -> usize {
        let a = shape(k);
        let hx = if a == 0 { 0 } else { (p[0] >> (32 - a)) as usize };
        let hy = if a == k { 0 } else { (p[1] >> (32 - (k - a))) as usize };
        (hx << (k - a)) | hy
    }

    /// The order arrays and the level grids, from the points.
    fn rebuild_tables(&mut self) {
        let m = self.m;
        for (i, p) in self.pts.iter().enumerate() {
            for (order, &v) in self.order.iter_mut().zip(p) {
                order[(v >> (32 - m)) as usize] = i as u32;
            }
        }
        for k in 1..=self.to {
            for i in 0..1u32 << k {
                let id = self.cell(k, self.pts[i as usize]);
                self.grid[k as usize][id] = i;
            }
        }
    }

    /// The first move of the stage whose last level is k (see `Params::grow`).
    fn stage_start(&self, k: u32) -> u64 {
        // Every level with a floor (the held ones, those kept) is in the energy from the start.
        let floored = self.floors.iter().rposition(|&f| f > 0).map_or(0, |i| i as u32 + 1);
        let k0 = self.params.from.max(2).max(floored).min(self.m);
        // With a floor every level is in the energy from the start: a growth stage without level M
        // would leave the full set unguarded, and it could not climb back to the floor.
        if self.params.grow == 0 || self.floors[self.m as usize - 1] > 0 || k <= k0 {
            return 0;
        }
        self.params.grow.saturating_mul((1u64 << k) - (1u64 << k0))
    }

    /// Set the active levels and the depth proposal for the current move count; rebuild the grids.
    fn set_stage(&mut self) {
        let mut to = self.m;
        while to > 1 && self.stage_start(to) > self.moves {
            to -= 1;
        }
        self.to = to;
        // Depths to + deep − 1 at most; below to − coarse the weight halves per level.
        let depths = (to + self.params.deep).clamp(1, 32);
        let lo = to.saturating_sub(self.params.coarse);
        let mut acc = 0u64;
        self.depth_cdf = (0..depths)
            .map(|d| {
                acc += if d >= lo { 1 << 20 } else { (1u64 << 20) >> (lo - d).min(20) };
                acc
            })
            .collect();
        self.rebuild_tables();
    }

    /// Set the target S and rebuild the energy, the counts and the conflict list: O(N).
    fn set_target(&mut self, s: u128) {
        self.target = s;
        for k in 1..=self.m {
            let sk = s.max(self.floors[k as usize - 1]);
            let t = sk.div_ceil(1u128 << k).min(u64::MAX as u128) as u64;
            self.tk[k as usize] = t;
            self.reach[k as usize] = isqrt(t.saturating_sub(1));
        }
        self.conf.cc.iter_mut().for_each(|c| *c = 0);
        let mut e = 0i64;
        let mut pairs = Vec::new();
        for k in self.params.from..=self.to {
            for i in 0..1u32 << k {
                pairs.clear();
                e += self.scan(k, i, self.pts[i as usize], |z| z > i, &mut pairs);
                for &(a, b) in &pairs {
                    self.conf.cc[a as usize] += 1;
                    self.conf.cc[b as usize] += 1;
                }
            }
        }
        self.energy = e;
        self.conf.clear();
        for i in 0..self.pts.len() as u32 {
            if self.conf.cc[i as usize] > 0 {
                self.conf.insert(i);
            }
        }
    }

    #[inline]
    fn weight(&self, k: u32, d2: u64) -> i64 {
        let t = self.tk[k as usize];
        let g = (t - d2) as f64 / t as f64;
        1 + (W * g * g) as i64
    }

    /// Σ w over the points z of level k (z ≠ j, `count(z)`) at d² < T_k from the position p of
    /// point j; pushes the pairs (j, z).
    fn scan(&self, k: u32, j: u32, p: [u32; 2], count: impl Fn(u32) -> bool, out: &mut Vec<(u32, u32)>) -> i64 {
        let a = shape(k);
        let b = k - a;
        let r = self.reach[k as usize] as i64;
        let t = self.tk[k as usize];
        let span = |v: u32, bits: u32| -> (i64, i64) {
            let cells = 1i64 << bits;
            let lo = (v as i64 - r) >> (32 - bits);
            let hi = (v as i64 + r) >> (32 - bits);
            if hi - lo + 1 >= cells {
                (0, cells - 1)
            } else {
                (lo, hi)
            }
        };
        let (xlo, xhi) = span(p[0], a);
        let (ylo, yhi) = span(p[1], b);
        let g = &self.grid[k as usize];
        let mut sum = 0i64;
        for cx in xlo..=xhi {
            let row = (cx.rem_euclid(1 << a) as usize) << b;
            for cy in ylo..=yhi {
                let z = g[row | cy.rem_euclid(1 << b) as usize];
                if z == j || !count(z) {
                    continue;
                }
                let d2 = d2_torus(p, self.pts[z as usize]);
                if d2 < t {
                    sum += self.weight(k, d2);
                    out.push((j, z));
                }
            }
        }
        sum
    }

    /// Apply the flip (coordinate c, depth d) at point i; the moved points are left in `moved`.
    fn flip(&mut self, c: usize, d: u32, i: u32) {
        let m = self.m;
        let bit = 1u32 << (31 - d);
        self.moved.clear();
        if d < m {
            let v = (self.pts[i as usize][c] >> (32 - m)) as usize;
            let h = 1usize << (m - d - 1);
            let base = v >> (m - d) << (m - d);
            let (lo, hi) = self.order[c][base..base + 2 * h].split_at_mut(h);
            lo.swap_with_slice(hi);
            self.moved.extend_from_slice(&self.order[c][base..base + 2 * h]);
        } else {
            self.moved.push(i);
        }
        let moved = std::mem::take(&mut self.moved);
        for &j in &moved {
            self.pts[j as usize][c] ^= bit;
        }
        // A level-k cell uses the a_k (x) or k − a_k (y) leading digits: only those change cells.
        for &j in &moved {
            let p = self.pts[j as usize];
            for k in level_of(j)..=self.to {
                let used = if c == 0 { shape(k) } else { k - shape(k) };
                if d < used {
                    let id = self.cell(k, p);
                    self.grid[k as usize][id] = j;
                }
            }
        }
        self.moved = moved;
    }

    /// Σ w over the pairs with a moved point (each once), pushing them to `out`.
    fn moved_energy(&self, out: &mut Vec<(u32, u32)>) -> i64 {
        let mut e = 0;
        for &j in &self.moved {
            let p = self.pts[j as usize];
            for k in level_of(j).max(self.params.from)..=self.to {
                e += self.scan(k, j, p, |z| self.stamp[z as usize] != self.stamp_id || z > j, out);
            }
        }
        e
    }

    fn aimed_depth(&mut self, i: u32) -> u32 {
        let l = level_of(i).max(self.params.from).min(self.to);
        let lo = (l / 2).saturating_sub(1);
        let hi = (l + self.params.deep).saturating_sub(3).clamp(lo + 1, 32);
        let cheap = self.m.saturating_sub(8);
        // Weight 2^-(cheap − d) below `cheap`: rejection sampling on a uniform depth.
        loop {
            let d = lo + self.rng.below((hi - lo) as u64) as u32;
            if d >= cheap || self.rng.below(1 << (cheap - d).min(30)) == 0 {
                return d;
            }
        }
    }

    fn depth(&mut self) -> u32 {
        let total = *self.depth_cdf.last().unwrap();
        let u = self.rng.below(total);
        self.depth_cdf.iter().position(|&c| u < c).unwrap() as u32
    }

    /// One proposed move; returns whether it was accepted.
    pub fn step(&mut self) -> bool {
        if self.phase & 255 == 0 {
            self.temp = self.temperature();
        }
        let n = self.pts.len() as u64;
        let i = if !self.conf.bad.is_empty() && self.rng.unit() < self.params.schedule.focus {
            self.conf.bad[self.rng.below(self.conf.bad.len() as u64) as usize]
        } else {
            self.rng.below(n) as u32
        };
        let c = self.rng.below(2) as usize;
        let d = if self.params.aim { self.aimed_depth(i) } else { self.depth() };
        self.moves += 1;
        let (mut before, mut after) = (std::mem::take(&mut self.before), std::mem::take(&mut self.after));
        before.clear();
        after.clear();
        // Mark the moved set (the same before and after: a flip keeps the node's membership).
        self.flip(c, d, i);
        self.stamp_id = self.stamp_id.wrapping_add(1);
        if self.stamp_id == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.stamp_id = 1;
        }
        for &j in &self.moved {
            self.stamp[j as usize] = self.stamp_id;
        }
        let e1 = self.moved_energy(&mut after);
        self.flip(c, d, i);
        let e0 = self.moved_energy(&mut before);
        let delta = e1 - e0;
        let accept = metropolis(delta, self.temp, &mut self.rng);
        if accept {
            self.flip(c, d, i);
            self.accepted += 1;
            self.energy += delta;
            self.conf.replace_pairs(&before, &after);
        }
        self.before = before;
        self.after = after;
        if accept && self.energy == 0 {
            self.record();
        }
        self.phase += 1;
        if self.phase >= self.params.schedule.cycle {
            self.phase = 0;
        }
        if self.to < self.m && self.moves >= self.stage_start(self.to + 1) {
            // The next level joins: a new target over the active levels.
            self.set_stage();
            let s = prefix_quality_upto(&self.pts, self.to);
            let f = self.params.from as usize - 1;
            self.set_target(next_target(*s[f..self.to as usize].iter().min().unwrap()));
        }
        accept
    }

    /// E = 0: every active level has s_k ≥ S. Measure exactly, keep if best (only once every level
    /// is in the energy: a state of the growth stages is not judged on all levels), raise the target.
    fn record(&mut self) {
        let s = prefix_quality_upto(&self.pts, self.to);
        let f = self.params.from as usize - 1;
        if self.to == self.m && self.better(&s) {
            self.best_s.clone_from(&s);
            self.best_pts.clone_from(&self.pts);
        }
        self.set_target(next_target(*s[f..self.to as usize].iter().min().unwrap()));
    }

    /// Whether a state with s vector `s` (every level) beats the best: it meets the floors (or the best
    /// does not), then the larger leximin over the levels counted.
    fn better(&self, s: &[u128]) -> bool {
        let f = self.params.from as usize - 1;
        let meets = |v: &[u128]| v.iter().zip(&self.floors).all(|(a, b)| a >= b);
        (meets(s), leximin(&s[f..])) > (meets(&self.best_s), leximin(&self.best_s[f..]))
    }

    /// Make up to `moves` moves, stopping early (between moves) when `stop` is set; returns the
    /// number made.
    pub fn run(&mut self, moves: u64, stop: &AtomicBool) -> u64 {
        let mut done = 0;
        while done < moves {
            if done & 1023 == 0 && stop.load(Ordering::Relaxed) {
                break;
            }
            self.step();
            done += 1;
        }
        done
    }

    /// The state as u64 words: everything the chain's future depends on.
    pub fn save(&self) -> Vec<u64> {
        let (p, t) = (&self.params, &self.params.schedule);
        let mut w = vec![VERSION, self.m as u64];
        w.extend([t.t_hi.to_bits(), t.t_lo.to_bits(), t.cycle, t.focus.to_bits(), p.deep as u64, p.coarse as u64, p.from as u64, p.grow, p.aim as u64]);
        w.extend([p.floor as u64, (p.floor >> 64) as u64]);
        w.push(p.hold as u64);
        for &f in &self.floors {
            w.extend([f as u64, (f >> 64) as u64]);
        }
        w.extend(self.rng.state());
        w.extend([self.moves, self.accepted, self.phase, self.temp.to_bits()]);
        w.extend([self.target as u64, (self.target >> 64) as u64]);
        for &s in &self.best_s {
            w.extend([s as u64, (s >> 64) as u64]);
        }
        let pack = |p: &[u32; 2]| (p[0] as u64) << 32 | p[1] as u64;
        w.extend(self.pts.iter().map(pack));
        w.extend(self.best_pts.iter().map(pack));
        w.push(self.conf.bad.len() as u64);
        w.extend(self.conf.bad.iter().map(|&b| b as u64));
        w
    }

    /// A chain from `save`'s words.
    pub fn restore(w: &[u64]) -> Result<Chain> {
        let bad_state = || crate::Error("not a saved sequence-annealing state (wrong version or truncated)".into());
        if w.len() < 27 || w[0] != VERSION || !(1..=MAX_M as u64).contains(&w[1]) {
            return Err(bad_state());
        }
        let m = w[1] as u32;
        let n = 1usize << m;
        // After the full set's floor: the held levels and every level's floor.
        let extra = 1 + 2 * m as usize;
        if w.len() < 27 + extra {
            return Err(bad_state());
        }
        let floors: Vec<u128> = (0..m as usize).map(|k| w[14 + 2 * k] as u128 | (w[15 + 2 * k] as u128) << 64).collect();
        let params = Params {
            schedule: Schedule { t_hi: f64::from_bits(w[2]), t_lo: f64::from_bits(w[3]), cycle: w[4], focus: f64::from_bits(w[5]) },
            deep: w[6] as u32,
            coarse: w[7] as u32,
            from: w[8] as u32,
            grow: w[9],
            aim: w[10] != 0,
            floor: w[11] as u128 | (w[12] as u128) << 64,
            hold: w[13] as u32,
            keep: Vec::new(), // merged into the saved floors
        };
        let w = &w[2 + extra..]; // the words after the floors sit where version 1 had them
        let head = 21 + 2 * m as usize;
        if w.len() < head + 2 * n + 1 {
            return Err(bad_state());
        }
        let unpack = |v: u64| [(v >> 32) as u32, v as u32];
        let pts: Vec<[u32; 2]> = w[head..head + n].iter().map(|&v| unpack(v)).collect();
        let best_pts: Vec<[u32; 2]> = w[head + n..head + 2 * n].iter().map(|&v| unpack(v)).collect();
        let nb = w[head + 2 * n] as usize;
        if w.len() != head + 2 * n + 1 + nb {
            return Err(bad_state());
        }
        let mut c = Chain::new(pts, 0, params)?;
        c.floors = floors; // the start's, not the saved points'
        check_sequence(&best_pts)?;
        c.rng = Rng::from_state([w[11], w[12], w[13], w[14]]);
        c.moves = w[15];
        c.accepted = w[16];
        c.phase = w[17];
        c.temp = f64::from_bits(w[18]);
        let target = w[19] as u128 | (w[20] as u128) << 64;
        c.best_s = (0..m as usize).map(|k| w[21 + 2 * k] as u128 | (w[22 + 2 * k] as u128) << 64).collect();
        c.set_stage();
        c.best_pts = best_pts;
        c.set_target(target);
        // The conflict list in its saved order (the focus draws index into it).
        let bad: Vec<u32> = w[head + 2 * n + 1..].iter().map(|&b| b as u32).collect();
        let mut have = c.conf.bad.clone();
        let mut want = bad.clone();
        have.sort_unstable();
        want.sort_unstable();
        if have != want {
            bail!("inconsistent saved state: the conflict list does not match the points");
        }
        c.conf.clear();
        bad.iter().for_each(|&b| c.conf.insert(b));
        Ok(c)
    }

    /// (energy, per-point counts) recomputed from scratch (for tests).
    pub fn recompute(&self) -> (i64, Vec<u32>) {
        let mut c = self.clone();
        c.set_target(self.target);
        (c.energy, c.conf.cc)
    }

    pub fn conflict_counts(&self) -> &[u32] {
        &self.conf.cc
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
}

/// The start of set `index` of a run: Sobol's (0,2)-sequence, Owen-scrambled with the set's seed.
pub fn start(m: u32, seed: u64) -> Vec<[u32; 2]> {
    let mut p = sobol02(m);
    owen32(&mut p, seed);
    p
}

/// Several independent sets (one chain each, seeds derived from one seed).
#[derive(Clone, Debug)]
pub struct Optimizer {
    pub m: u32,
    pub seed: u64,
    pub chains: Vec<Chain>,
}

impl Optimizer {
    pub fn new(m: u32, sets: usize, seed: u64, params: Params) -> Result<Optimizer> {
        if !(1..=MAX_M).contains(&m) {
            bail!("m must be in 1..={MAX_M}, got {m}");
        }
        if sets == 0 {
            bail!("at least one set");
        }
        let chains = (0..sets)
            .into_par_iter()
            .map(|s| {
                let cs = super::anneal::chain_seed(seed, s);
                Chain::new(start(m, cs), cs ^ 0x5EC0_0000, params.clone())
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Optimizer { m, seed, chains })
    }

    /// Like `new`, but every set starts from the given (0,2)-sequence (2^m points) instead of a
    /// scrambled Sobol', its `scramble` leading digits Owen-scrambled with the set's seed (0: the
    /// start as given, the sets then differ by their move streams only; the flips keep it a
    /// sequence, and make the sets differ at coarse scales). Errors if it is not a sequence.
    pub fn from_start(start: &[[u32; 2]], sets: usize, seed: u64, scramble: u32, params: Params) -> Result<Optimizer> {
        if sets == 0 {
            bail!("at least one set");
        }
        let n = start.len();
        if n < 2 || !n.is_power_of_two() || n > 1 << MAX_M {
            bail!("a start sequence needs 2^m points with 1 ≤ m ≤ {MAX_M}, got {n}");
        }
        let chains = (0..sets)
            .into_par_iter()
            .map(|s| {
                let cs = super::anneal::chain_seed(seed, s);
                let mut p = start.to_vec();
                owen_leading(&mut p, cs, scramble);
                Chain::new(p, cs ^ 0x5EC0_0000, params.clone())
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Optimizer { m: n.trailing_zeros(), seed, chains })
    }

    /// Every chain makes up to `moves` more moves (in parallel); stops early when `stop` is set.
    pub fn run(&mut self, moves: u64, stop: &AtomicBool) {
        self.chains.par_iter_mut().for_each(|c| {
            c.run(moves, stop);
        });
    }

    /// Run every chain until it has made `total` moves in all (or `stop`).
    pub fn run_to(&mut self, total: u64, stop: &AtomicBool) {
        self.chains.par_iter_mut().for_each(|c| {
            let left = total.saturating_sub(c.moves);
            c.run(left, stop);
        });
    }

    pub fn save(&self) -> Vec<u64> {
        let mut w = vec![self.m as u64, self.seed, self.chains.len() as u64];
        for c in &self.chains {
            let s = c.save();
            w.push(s.len() as u64);
            w.extend(s);
        }
        w
    }

    pub fn restore(w: &[u64]) -> Result<Optimizer> {
        if w.len() < 3 {
            bail!("not a saved sequence-optimiser state");
        }
        let (m, seed, k) = (w[0] as u32, w[1], w[2] as usize);
        let mut parts = Vec::with_capacity(k);
        let mut at = 3;
        for _ in 0..k {
            let len = *w.get(at).ok_or_else(|| crate::Error("truncated sequence-optimiser state".into()))? as usize;
            let part = w.get(at + 1..at + 1 + len).ok_or_else(|| crate::Error("truncated sequence-optimiser state".into()))?;
            parts.push(part);
            at += 1 + len;
        }
        if at != w.len() || k == 0 {
            bail!("not a saved sequence-optimiser state");
        }
        let chains = parts.into_par_iter().map(Chain::restore).collect::<Result<Vec<_>>>()?;
        if chains.iter().any(|c| c.m != m) {
            bail!("inconsistent saved state: sets of different sizes");
        }
        Ok(Optimizer { m, seed, chains })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The slow reference: every aligned block of every level, every shape, counted in a map.
    fn is_sequence_slow(p: &[[u32; 2]]) -> bool {
        let m = p.len().trailing_zeros();
        for k in 0..=m {
            for blk in 0..p.len() >> k {
                let block = &p[blk << k..(blk + 1) << k];
                for a in 0..=k {
                    let mut cells = std::collections::HashSet::new();
                    for q in block {
                        let cx = (q[0] as u64) >> (32 - a);
                        let cy = (q[1] as u64) >> (32 - (k - a));
                        if !cells.insert((cx, cy)) {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }

    fn brute_s(p: &[[u32; 2]]) -> Vec<u128> {
        let m = p.len().trailing_zeros();
        (1..=m)
            .map(|k| {
                let n = 1usize << k;
                let mut best = u64::MAX;
                for i in 0..n {
                    for j in i + 1..n {
                        let dx = (p[i][0] as i64 - p[j][0] as i64).unsigned_abs();
                        let dy = (p[i][1] as i64 - p[j][1] as i64).unsigned_abs();
                        let (dx, dy) = (dx.min((1u64 << 32) - dx), dy.min((1u64 << 32) - dy));
                        best = best.min(dx * dx + dy * dy);
                    }
                }
                (best as u128) << k
            })
            .collect()
    }

    fn brute_energy(c: &Chain) -> (i64, Vec<u32>) {
        let n = c.pts.len();
        let mut cc = vec![0u32; n];
        let mut e = 0;
        for k in c.params.from..=c.to {
            // Level k's threshold from the target (and the floor at the full level), not from the chain's tables.
            let sk = c.target.max(c.floors[k as usize - 1]);
            let t = sk.div_ceil(1u128 << k).min(u64::MAX as u128) as u64;
            assert_eq!(t, c.tk[k as usize]);
            for i in 0..1usize << k {
                for j in i + 1..1usize << k {
                    let d2 = d2_torus(c.pts[i], c.pts[j]);
                    if d2 < t {
                        e += c.weight(k, d2);
                        cc[i] += 1;
                        cc[j] += 1;
                    }
                }
            }
        }
        (e, cc)
    }

    #[test]
    fn sobol_is_a_sequence_and_the_check_catches_breaks() {
        for m in 1..=9 {
            let p = sobol02(m);
            assert!(is_sequence_slow(&p));
            assert!(check_sequence(&p).is_ok());
            let mut q = start(m, 5);
            assert!(is_sequence_slow(&q));
            // Exchanging two points of different halves breaks some block (or is caught).
            if m >= 2 {
                q.swap(0, 1 << (m - 1));
                assert_eq!(check_sequence(&q).is_ok(), is_sequence_slow(&q));
                q.swap(0, 1 << (m - 1));
                let last = q.len() - 1;
                q[last][1] ^= 1 << 31;
                assert!(!is_sequence_slow(&q));
                assert!(check_sequence(&q).is_err());
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Random flips keep the sequence property (checked by the slow counter) and the tables
        /// exact; the incremental energy and counts match a brute-force recount; the best state is
        /// a sequence with the recorded s_k (brute force).
        #[test]
        fn annealing_keeps_the_sequence_and_exact_books(m in 1u32..=7, seed in any::<u64>(), steps in 1usize..600, coarse in 0u32..8) {
            // A floor on the full set of 0, half or all of the start's s_M (met at the start), or twice it (not met).
            let s_full = prefix_quality(&start(m, seed))[m as usize - 1];
            let floor = s_full * ((seed >> 8) % 5) as u128 / 2;
            // Hold none, some or all of the levels at the start's s_k.
            let hold = ((seed >> 16) % (m as u64 + 1)) as u32;
            let start_s = prefix_quality(&start(m, seed));
            // Keep none, some or all of the levels at 3/4 of the start's s_k (met at the start).
            let keep: Vec<u128> = start_s.iter().take(((seed >> 24) % (m as u64 + 1)) as usize).map(|s| s * 3 / 4).collect();
            let params = Params { schedule: Schedule { t_hi: 0.5, t_lo: 0.01, cycle: 97, focus: 0.6 }, deep: 6, coarse, from: 1 + (seed % m as u64) as u32, grow: seed % 3, aim: seed % 2 == 1, floor, hold, keep: keep.clone() };
            let mut c = Chain::new(start(m, seed), seed, params).unwrap();
            let stop = AtomicBool::new(false);
            for _ in 0..steps {
                c.step();
            }
            prop_assert!(is_sequence_slow(&c.pts));
            let mut fresh = c.clone();
            fresh.rebuild_tables();
            prop_assert_eq!(&fresh.grid[..=c.to as usize], &c.grid[..=c.to as usize]);
            prop_assert_eq!(&fresh.order, &c.order);
            let (e, cc) = brute_energy(&c);
            prop_assert_eq!(c.energy, e);
            prop_assert_eq!(&c.conf.cc, &cc);
            let mut bad: Vec<u32> = (0..c.pts.len() as u32).filter(|&x| cc[x as usize] > 0).collect();
            let mut have = c.conf.bad.clone();
            bad.sort();
            have.sort();
            prop_assert_eq!(have, bad);
            prop_assert!(is_sequence_slow(&c.best_pts));
            prop_assert_eq!(brute_s(&c.best_pts), c.best_s.clone());
            if floor <= s_full {
                prop_assert!(c.best_s[m as usize - 1] >= floor, "the best state lost the floor");
                for (k, (&best, &start)) in c.best_s.iter().zip(&start_s).take(hold as usize).enumerate() {
                    prop_assert!(best >= start, "the best state lost held level {}", k + 1);
                }
                for (k, (&best, &f)) in c.best_s.iter().zip(&keep).enumerate() {
                    prop_assert!(best >= f, "the best state lost the floor of level {}", k + 1);
                }
            }
            prop_assert_eq!(prefix_quality(&c.pts), brute_s(&c.pts));
            // Save / restore continues identically.
            let mut r = Chain::restore(&c.save()).unwrap();
            c.run(300, &stop);
            r.run(300, &stop);
            prop_assert_eq!(&r.pts, &c.pts);
            prop_assert_eq!(r.save(), c.save());
        }
    }

    #[test]
    fn deterministic_for_a_seed_any_thread_count_and_slicing() {
        let d = Params::default();
        let params = Params { schedule: Schedule { cycle: 20_000, ..d.schedule }, grow: 40, ..d };
        let stop = AtomicBool::new(false);
        let run = |threads: usize, slices: &[u64]| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut o = Optimizer::new(8, 3, 42, params.clone()).unwrap();
                for &s in slices {
                    o.run(s, &stop);
                }
                o.save()
            })
        };
        let a = run(1, &[30_000]);
        let b = run(2, &[10_000, 5_000, 15_000]);
        assert_eq!(a, b);
        // Save in the middle, restore, continue: the same.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let c = pool.install(|| {
            let mut o = Optimizer::new(8, 3, 42, params.clone()).unwrap();
            o.run(12_345, &stop);
            let mut o = Optimizer::restore(&o.save()).unwrap();
            o.run_to(30_000, &stop);
            o.save()
        });
        assert_eq!(a, c);
        let other = run(1, &[30_000]);
        assert_eq!(a, other);
        let mut o = Optimizer::new(8, 3, 43, params).unwrap();
        o.run(30_000, &stop);
        assert_ne!(o.save(), a);
    }

    #[test]
    fn stop_flag_stops_and_improves_small_sequences() {
        let stop = AtomicBool::new(true);
        let mut c = Chain::new(start(6, 1), 1, Params::default()).unwrap();
        assert_eq!(c.run(1000, &stop), 0);
        let stop = AtomicBool::new(false);
        let s0 = *c.best_s.iter().min().unwrap();
        c.run(200_000, &stop);
        let s1 = *c.best_s.iter().min().unwrap();
        assert!(s1 > s0, "{s0} -> {s1}");
        assert!(check_sequence(&c.best_pts).is_ok());
    }

    #[test]
    fn rejects_bad_input() {
        assert!(Chain::new(vec![[0, 0]; 3], 0, Params::default()).is_err());
        assert!(Chain::new(vec![[0, 0]; 4], 0, Params::default()).is_err());
        assert!(Optimizer::new(0, 1, 0, Params::default()).is_err());
        assert!(Optimizer::new(21, 1, 0, Params::default()).is_err());
        assert!(Chain::restore(&[1, 2, 3]).is_err());
        let c = Chain::new(start(4, 3), 0, Params::default()).unwrap();
        let mut w = c.save();
        w.pop();
        assert!(Chain::restore(&w).is_err());
    }

    #[test]
    fn extending_keeps_the_prefix_and_gives_a_sequence() {
        for (k, m, seed) in [(1, 3, 1), (4, 7, 2), (6, 6, 3), (3, 9, 4)] {
            let mut c = Chain::new(start(k, seed), seed, Params::default()).unwrap();
            c.run(3000, &AtomicBool::new(false)); // an annealed prefix: still an Owen scramble of Sobol'
            let p = c.points().to_vec();
            let e = extend(&p, m, 7).unwrap();
            assert_eq!(e.len(), 1 << m);
            assert_eq!(&e[..1 << k], &p[..]);
            assert!(is_sequence_slow(&e));
            assert_eq!(extend(&p, m, 7).unwrap(), e); // seeded
        }
        let mut p = start(4, 1);
        p.swap(2, 3); // still a sequence, no longer in Sobol's order: relabelled, then extended
        assert!(check_sequence(&p).is_ok());
        let e = extend(&p, 6, 0).unwrap();
        assert_eq!(&e[..16], &sobol_labels(&p)[..]);
        assert_eq!(&e[..16], &start(4, 1)[..]);
        p.swap(1, 2); // not a sequence: the first two points are both in one half
        assert!(extend(&p, 6, 0).is_err());
        assert!(extend(&start(5, 1), 4, 0).is_err());
    }

    /// Whether the old `extend` (no relabelling) refuses p: it is not a flip image in its own order.
    fn extend_in_sobol_order_fails(p: &[[u32; 2]]) -> bool {
        let orig = sobol02(p.len().trailing_zeros());
        (0..2).any(|c| {
            let mut known = std::collections::HashMap::new();
            orig.iter().zip(p).any(|(o, q)| {
                (0..32u32).any(|d| {
                    let flip = ((o[c] ^ q[c]) >> (31 - d)) & 1;
                    *known.entry((d, leading(o[c], d))).or_insert(flip) != flip
                })
            })
        })
    }

    /// Sequences made without flips (pmj02's strata, pmj02bn's best candidates) and scrambled Sobol'
    /// with the halves of random aligned blocks swapped (not a flip image in that order) are, in Sobol's
    /// labelling, Owen scrambles of Sobol': they extend, and the relabelling keeps every prefix's points.
    #[test]
    fn sequences_of_every_construction_relabel_and_extend() {
        use crate::construct::pmj;
        let prefix_sets = |p: &[[u32; 2]], k: u32| {
            let mut v = p[..1 << k].to_vec();
            v.sort_unstable();
            v
        };
        for m in [2u32, 5, 8] {
            for seed in 0..4u64 {
                let mut cases: Vec<Vec<[u32; 2]>> = ["pmj02", "pmj02bn"]
                    .iter()
                    .map(|name| pmj::by_name(name, m, seed).unwrap().chunks_exact(2).map(|c| [c[0], c[1]]).collect())
                    .collect();
                let mut s = start(m, seed);
                let mut rng = crate::bits::Rng::new(seed + 11);
                for k in 1..=m {
                    for b in 0..1usize << (m - k) {
                        if rng.below(2) == 1 {
                            let (lo, hi) = s[b << k..(b + 1) << k].split_at_mut(1 << (k - 1));
                            lo.swap_with_slice(hi);
                        }
                    }
                }
                assert!(m < 5 || extend_in_sobol_order_fails(&s), "the reordered copy needs the relabelling");
                cases.push(s);
                for p in cases {
                    assert!(check_sequence(&p).is_ok());
                    let q = sobol_labels(&p);
                    assert!((1..=m).all(|k| prefix_sets(&p, k) == prefix_sets(&q, k)));
                    let e = extend(&p, m + 2, seed).unwrap();
                    assert_eq!(&e[..1 << m], &q[..]);
                    assert!(is_sequence_slow(&e));
                }
            }
        }
    }

    #[test]
    fn a_given_start_is_where_every_set_begins() {
        let p = start(5, 9);
        let o = Optimizer::from_start(&p, 2, 4, 0, Params::default()).unwrap();
        assert_eq!(o.m, 5);
        assert!(o.chains.iter().all(|c| c.points() == &p[..] && c.best_s == prefix_quality(&p)));
        let o = Optimizer::from_start(&p, 2, 4, 3, Params::default()).unwrap();
        let (a, b) = (o.chains[0].points(), o.chains[1].points());
        assert!(a != b && is_sequence_slow(a) && is_sequence_slow(b));
        // only the 3 leading digits moved
        assert!(a.iter().zip(&p).all(|(q, r)| (q[0] ^ r[0]) >> 29 << 29 == q[0] ^ r[0] && (q[1] ^ r[1]) >> 29 << 29 == q[1] ^ r[1]));
        let mut broken = p.clone();
        broken[1] = [p[0][0] ^ 1, p[0][1] ^ 1]; // points 0 and 1 in one quadrant: not a (0,1,2)-net
        assert!(Optimizer::from_start(&broken, 1, 0, 0, Params::default()).is_err());
        assert!(Optimizer::from_start(&p[..24], 1, 0, 0, Params::default()).is_err());
        assert!(Optimizer::from_start(&p, 0, 0, 0, Params::default()).is_err());
    }
}
