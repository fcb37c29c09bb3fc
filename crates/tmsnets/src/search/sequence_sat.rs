//! Progressive (0,2)-sequences as a satisfiability problem: one Boolean variable per flip of the
//! x and y digit trees (every sequence is an Owen scramble of Sobol' in Sobol's labelling, see
//! `sequence_bound`), and clauses that forbid every pair of points from being too close for the
//! smallest prefix holding both. A CDCL solver (the Python side hands the clauses to CaDiCaL)
//! learns which flips clash, where the branch and bound of `sequence_bound` can only cut.
//!
//! Points are known to cells of side 2^-D (the flips of digits 0..D). Two readings of a cell:
//! - `Reading::Farthest` (a proof): a pair is forbidden when even the farthest points of its two
//!   cells are too close. Every real sequence satisfies these clauses, so "unsatisfiable" proves
//!   that no (0,2)-sequence of 2^m points has r_k ≥ r for every k = 1..m.
//! - `Reading::Nearest` (a construction): a pair is forbidden when the nearest points of its cells
//!   may be too close. Any model is then a real sequence reaching r, wherever the points sit in
//!   their cells (`realize` puts them at the centres).
//!
//! The encoding. For a pair (i, j) and one axis, let e be the first digit where their unscrambled
//! coordinates differ: digits above e share their flips, digit e differs after any flip, and
//! below e each point has its own flips. With s the scrambled digit e of i and B the value of a
//! point's digits e+1..D (C = its complement), the cells are C_i + B_j + 1 apart if s = 0 and
//! C_j + B_i + 1 if s = 1 (for e = 0 the torus joins both ends, and both sums count). So the
//! distance is a sum of two numbers, each a comparison of one point's own digits: auxiliary
//! variables "B ≤ v" and "C ≤ v" per point, "cells ≤ c apart" per pair and axis, and one clause
//! per corner of the forbidden quarter disc cx^2 + cy^2 < s_min. Every auxiliary variable is only
//! implied by what it names (never the converse), which keeps both readings exact: a real
//! assignment extends to a model by giving each auxiliary variable its true value.

use super::sequence_bound::question;
use crate::{bail, Result};
use std::collections::HashMap;

/// How a pair of cells is read: by its farthest points (proofs) or its nearest (constructions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    Farthest,
    Nearest,
}

/// The clauses for one (m, target, cell depth, reading), DIMACS style: variables 1..=nvars,
/// every clause ends with 0. Built whole by `new`, or pair by pair (`lazy`, then `add_pair` for the
/// pairs a model violates): a subset of the clauses that is unsatisfiable is still a proof, and a
/// model that violates no pair satisfies them all.
pub struct SequenceCnf {
    pub m: u32,
    pub cells: u32,
    pub reading: Reading,
    pub nvars: i32,
    pub clauses: Vec<i32>,
    /// The unscrambled digits of every label (bit d = digit d): x the radical inverse, y Sobol's.
    digits: [Vec<u32>; 2],
    /// The flip variable of node (axis, depth, prefix).
    node_var: HashMap<(usize, u32, u32), i32>,
    /// The variable fixed true (clauses drop its negation).
    truth: i32,
    /// "value of point j's digits from..D (complemented or not) ≤ v", keyed (axis, j, from, complement, v).
    at_most: HashMap<(usize, u32, u32, bool, u64), i32>,
    /// Per prefix level k (the smallest prefix holding a pair is that of its later point): the
    /// corners (ax, by) of the forbidden region, cx ≤ ax and cy ≤ by meaning cx^2 + cy^2 < s_min.
    corners: Vec<Vec<(u64, u64)>>,
    /// Whether the clauses of pair (i, j), i < j, are in: index j (j - 1) / 2 + i.
    added: Vec<bool>,
    pairs_added: usize,
}

/// The smallest integer s (squared distance on the 2^D grid) with r_k0 ≥ num/den, in the exact
/// form of `sequence_bound`: 3 (s 2^k0 den)^2 ≥ (2 num G^2)^2.
fn smallest_d2(k0: u32, num: u64, den: u64, g: u64) -> u64 {
    let rhs = 2 * num as u128 * (g as u128 * g as u128);
    let ok = |s: u64| {
        let lhs = ((s as u128) << k0) * den as u128;
        3 * lhs * lhs >= rhs * rhs
    };
    let (mut lo, mut hi) = (0u64, 2 * g * g);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// The first digit (0 = most significant) where two unscrambled coordinates differ.
fn first_difference(a: u32, b: u32) -> u32 {
    (a ^ b).trailing_zeros()
}

fn pair_index(i: u32, j: u32) -> usize {
    j as usize * (j as usize - 1) / 2 + i as usize
}

impl SequenceCnf {
    /// Every clause: the flips, the symmetry and every pair.
    pub fn new(m: u32, target: &str, cells: u32, reading: Reading) -> Result<Self> {
        let mut cnf = Self::lazy(m, target, cells, reading)?;
        for j in 0..1u32 << m {
            for i in 0..j {
                cnf.add_pair(i, j);
            }
        }
        Ok(cnf)
    }

    /// The flip variables and the symmetry clauses only; pairs come with `add_pair`.
    pub fn lazy(m: u32, target: &str, cells: u32, reading: Reading) -> Result<Self> {
        let ((num, den), digits) = question(m, target, cells, "the sequence SAT encoding")?;
        let n = 1u32 << m;
        let mut node_var = HashMap::new();
        let mut nvars = 0;
        for (a, dig) in digits.iter().enumerate() {
            for d in 0..cells {
                let mut prefixes: Vec<u32> = dig.iter().map(|&u| u & ((1u32 << d) - 1)).collect();
                prefixes.sort_unstable();
                prefixes.dedup();
                for p in prefixes {
                    nvars += 1;
                    node_var.insert((a, d, p), nvars);
                }
            }
        }
        let g = 1u64 << cells;
        let half = g / 2;
        let lowest = match reading {
            Reading::Farthest => 2,
            Reading::Nearest => 0,
        };
        let corners = (0..=m)
            .map(|k0| {
                let s_min = smallest_d2(k0, num, den, g);
                let mut corners: Vec<(u64, u64)> = Vec::new();
                let mut ax = lowest;
                while ax <= half && ax * ax + lowest * lowest < s_min {
                    let by = (s_min - ax * ax - 1).isqrt().min(half);
                    match corners.last_mut() {
                        Some(last) if last.1 == by => last.0 = ax,
                        _ => corners.push((ax, by)),
                    }
                    ax += 1;
                }
                corners
            })
            .collect();
        let npairs = n as usize * (n as usize - 1) / 2;
        let mut cnf = SequenceCnf {
            m,
            cells,
            reading,
            nvars,
            clauses: Vec::new(),
            digits,
            node_var,
            truth: 0,
            at_most: HashMap::new(),
            corners,
            added: vec![false; npairs],
            pairs_added: 0,
        };
        cnf.truth = cnf.var();
        cnf.clause(&[cnf.truth]);
        // The torus translation by 1/2 and the digit complement keep every distance: the depth-0
        // flip and the depth-1 flip of prefix 0 may be taken as 0 on each axis (as in sequence_bound).
        for a in 0..2 {
            let (v0, v1) = (cnf.node_var[&(a, 0, 0)], cnf.node_var[&(a, 1, 0)]);
            cnf.clause(&[-v0]);
            cnf.clause(&[-v1]);
        }
        Ok(cnf)
    }

    /// How many pairs have their clauses in, of how many.
    pub fn pairs(&self) -> (usize, usize) {
        (self.pairs_added, self.added.len())
    }

    /// A pair's distance on one axis is at most t: never more than half the circle (true); else
    /// the cells are at most t - 1 (farthest reading) or t + 1 (nearest) apart.
    fn cells_bound(&self, t: u64) -> Option<u64> {
        let half = 1u64 << (self.cells - 1);
        let far = match self.reading {
            Reading::Farthest => t - 1, // t ≥ 2
            Reading::Nearest => t + 1,
        };
        (t < half && far < half).then_some(far)
    }

    /// The clauses forbidding points i < j from being too close for the prefix of j.
    pub fn add_pair(&mut self, i: u32, j: u32) {
        let idx = pair_index(i, j);
        if self.added[idx] {
            return;
        }
        self.added[idx] = true;
        self.pairs_added += 1;
        let k0 = 32 - j.leading_zeros();
        let corners = std::mem::take(&mut self.corners[k0 as usize]);
        let (mut cx, mut cy) = (HashMap::new(), HashMap::new());
        for &(ax, by) in &corners {
            let px = match self.cells_bound(ax) {
                Some(c) => self.apart_at_most(0, i, j, c, &mut cx),
                None => self.truth,
            };
            let py = match self.cells_bound(by) {
                Some(c) => self.apart_at_most(1, i, j, c, &mut cy),
                None => self.truth,
            };
            self.clause(&[-px, -py]);
        }
        self.corners[k0 as usize] = corners;
    }

    /// The pairs whose clauses these flips violate (flip literals, as from a model), read with
    /// the true values of the auxiliary variables: exactly what the full clause set forbids.
    pub fn violated_pairs(&self, flips: &[i32]) -> Result<Vec<(u32, u32)>> {
        let pts = self.realize(flips)?;
        let d = self.cells;
        let g = 1u64 << d;
        let cell = |v: u32| (v >> (32 - d)) as u64;
        let apart = |a: u32, b: u32| {
            let t = (cell(a) + g - cell(b)) % g;
            t.min(g - t)
        };
        let mut out = Vec::new();
        for j in 1..pts.len() as u32 {
            let corners = &self.corners[(32 - j.leading_zeros()) as usize];
            for i in 0..j {
                let (p, q) = (pts[i as usize], pts[j as usize]);
                let (dx, dy) = (apart(p[0], q[0]), apart(p[1], q[1]));
                let near = |t: u64, c: u64| self.cells_bound(t).is_none_or(|b| c <= b);
                if corners.iter().any(|&(ax, by)| near(ax, dx) && near(by, dy)) {
                    out.push((i, j));
                }
            }
        }
        Ok(out)
    }

    fn var(&mut self) -> i32 {
        self.nvars += 1;
        self.nvars
    }

    fn clause(&mut self, lits: &[i32]) {
        let truth = self.truth;
        self.clauses.extend(lits.iter().copied().filter(|&l| l != -truth));
        self.clauses.push(0);
    }

    /// The literal "scrambled digit d of label j on axis a is 1".
    fn digit(&self, a: usize, j: u32, d: u32) -> i32 {
        let u = self.digits[a][j as usize];
        let v = self.node_var[&(a, d, u & ((1u32 << d) - 1))];
        if (u >> d) & 1 == 0 {
            v
        } else {
            -v
        }
    }

    /// A variable implied by "the number read from digits from..D of point j (their complements
    /// with `complement`) is at most v": one clause per way of being below v + 1.
    fn at_most(&mut self, a: usize, j: u32, from: u32, complement: bool, v: u64) -> i32 {
        let d = self.cells;
        let nb = d - from;
        if v + 1 >= 1u64 << nb {
            return self.truth;
        }
        if let Some(&x) = self.at_most.get(&(a, j, from, complement, v)) {
            return x;
        }
        let x = self.var();
        self.at_most.insert((a, j, from, complement, v), x);
        let bits: Vec<i32> = (from..d).map(|q| if complement { -self.digit(a, j, q) } else { self.digit(a, j, q) }).collect();
        let w = v + 1;
        for p in 0..nb as usize {
            if (w >> (nb as usize - 1 - p)) & 1 == 1 {
                // The digits above p equal w's and digit p is 0 < 1: the number is below w.
                let mut c: Vec<i32> = (0..p).map(|q| if (w >> (nb as usize - 1 - q)) & 1 == 1 { -bits[q] } else { bits[q] }).collect();
                c.push(bits[p]);
                c.push(x);
                self.clause(&c);
            }
        }
        x
    }

    /// A variable implied by "the cells of i and j on axis a are at most c apart" (in cells, on
    /// the circle of 2^D cells), for c < 2^(D-1).
    fn apart_at_most(&mut self, a: usize, i: u32, j: u32, c: u64, cache: &mut HashMap<u64, i32>) -> i32 {
        if let Some(&x) = cache.get(&c) {
            return x;
        }
        let x = self.var();
        cache.insert(c, x);
        let e = first_difference(self.digits[a][i as usize], self.digits[a][j as usize]);
        let s = self.digit(a, i, e);
        // s = 0: C_i + B_j + 1 ≤ c; s = 1: C_j + B_i + 1 ≤ c; both sums for e = 0.
        for (low, high, sign) in [(i, j, -s), (j, i, s)] {
            for v in 0..c {
                let cl = self.at_most(a, low, e + 1, true, v);
                let bh = self.at_most(a, high, e + 1, false, c - 1 - v);
                if e == 0 {
                    self.clause(&[-cl, -bh, x]);
                } else {
                    self.clause(&[-sign, -cl, -bh, x]);
                }
            }
        }
        x
    }

    /// The flip variables, in (axis, depth, prefix) order: (axis, depth, prefix, variable).
    pub fn nodes(&self) -> Vec<(usize, u32, u32, i32)> {
        let mut v: Vec<_> = self.node_var.iter().map(|(&(a, d, p), &x)| (a, d, p, x)).collect();
        v.sort_unstable();
        v
    }

    /// The literals of an Owen scramble's flips, read from its 32-bit points (label order, in
    /// Sobol's labelling): what a real sequence assigns to the flip variables.
    pub fn literals_of(&self, points: &[[u32; 2]]) -> Result<Vec<i32>> {
        if points.len() != 1 << self.m {
            bail!("expected {} points, got {}", 1u32 << self.m, points.len());
        }
        let mut lits = Vec::new();
        for (a, d, p, x) in self.nodes() {
            let mut flip = None;
            for (j, pt) in points.iter().enumerate() {
                let u = self.digits[a][j];
                if u & ((1u32 << d) - 1) == p {
                    let f = ((pt[a] >> (31 - d)) & 1) ^ ((u >> d) & 1);
                    if *flip.get_or_insert(f) != f {
                        bail!("the points are not an Owen scramble of Sobol' in Sobol's labelling (node {a}/{d}/{p})");
                    }
                }
            }
            lits.push(if flip == Some(1) { x } else { -x });
        }
        Ok(lits)
    }

    /// The points of a model (the solver's signed literals; flips read from variables 1..) at the
    /// centres of their cells, as 32-bit coordinates in label order.
    pub fn realize(&self, model: &[i32]) -> Result<Vec<[u32; 2]>> {
        let truth: HashMap<i32, bool> = model.iter().map(|&l| (l.abs(), l > 0)).collect();
        let d = self.cells;
        (0..1u32 << self.m)
            .map(|j| {
                let mut p = [0u32; 2];
                for (a, c) in p.iter_mut().enumerate() {
                    let u = self.digits[a][j as usize];
                    let mut v = 0u32;
                    for q in 0..d {
                        let x = self.node_var[&(a, q, u & ((1u32 << q) - 1))];
                        let Some(&f) = truth.get(&x) else { bail!("the model has no value for variable {x}") };
                        v = (v << 1) | (((u >> q) & 1) ^ f as u32);
                    }
                    *c = (v << (32 - d)) | (1u32 << (31 - d));
                }
                Ok(p)
            })
            .collect()
    }

    /// Whether the clauses hold for these flips (exactly: the auxiliary variables are only ever
    /// implied, so their least values, found by propagation, are the best chance).
    pub fn admits(&self, flips: &[i32]) -> bool {
        let mut value: Vec<Option<bool>> = vec![None; self.nvars as usize + 1];
        for &l in flips {
            value[l.unsigned_abs() as usize] = Some(l > 0);
        }
        let nodes = self.node_var.len();
        // Every clause ends with 0: the last piece of the split is the empty tail, not a clause.
        let mut clauses: Vec<&[i32]> = self.clauses.split(|&l| l == 0).collect();
        clauses.pop();
        // Auxiliary variables start false and become true when a clause forces them.
        for v in value.iter_mut().skip(nodes + 1) {
            *v = Some(false);
        }
        let holds = |value: &[Option<bool>], l: i32| value[l.unsigned_abs() as usize] == Some(l > 0);
        loop {
            let mut changed = false;
            for c in &clauses {
                if c.iter().any(|&l| holds(&value, l)) {
                    continue;
                }
                // Falsified: the one positive auxiliary literal, if any, is forced true.
                if let Some(&x) = c.iter().find(|&&l| l > 0 && l as usize > nodes) {
                    value[x as usize] = Some(true);
                    changed = true;
                } else {
                    return false;
                }
            }
            if !changed {
                return true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::sequence::prefix_quality;
    use super::super::sequence_bound::{parse_target, sobol_y_digits};

    fn xorshift(seed: u64) -> impl FnMut() -> u64 {
        let mut r = seed | 1;
        move || {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            r
        }
    }

    /// Random flip literals, the two symmetry flips of each axis at 0.
    fn random_flips(cnf: &SequenceCnf, rnd: &mut impl FnMut() -> u64) -> Vec<i32> {
        cnf.nodes()
            .into_iter()
            .map(|(_, d, p, x)| if (d == 0 || (d == 1 && p == 0)) || rnd() & 1 == 0 { -x } else { x })
            .collect()
    }

    /// The slow reading of two cells [a, a+1] and [b, b+1] of the 2^D circle, by every position on
    /// a grid 8 times finer: the farthest or nearest distance (in cells, times 8).
    fn cells_apart_slow(a: u64, b: u64, g: u64, reading: Reading) -> u64 {
        let g8 = 8 * g;
        let mut best = if reading == Reading::Farthest { 0 } else { u64::MAX };
        for x in 8 * a..=8 * a + 8 {
            for y in 8 * b..=8 * b + 8 {
                let t = (y + 2 * g8 - x) % g8;
                let t = t.min(g8 - t);
                best = if reading == Reading::Farthest { best.max(t) } else { best.min(t) };
            }
        }
        best
    }

    /// The obviously-correct test: every pair of cells read directly against its prefix's target.
    fn admits_slow(cnf: &SequenceCnf, flips: &[i32], num: u64, den: u64) -> bool {
        let pts = cnf.realize(flips).unwrap();
        let d = cnf.cells;
        let g = 1u64 << d;
        let cell = |v: u32| (v >> (32 - d)) as u64;
        for j in 0..pts.len() {
            for i in 0..j {
                let s8: u64 = (0..2).map(|a| cells_apart_slow(cell(pts[i][a]), cell(pts[j][a]), g, cnf.reading).pow(2)).sum();
                let k0 = 32 - (j as u32).leading_zeros();
                // r = s8/64 · 2^k0 / G^2 · √3/2 ≥ num/den  ⇔  3 (s8 2^k0 den)^2 ≥ (128 num G^2)^2
                let lhs = ((s8 as u128) << k0) * den as u128;
                let rhs = 128 * num as u128 * (g as u128 * g as u128);
                if 3 * lhs * lhs < rhs * rhs {
                    return false;
                }
            }
        }
        true
    }

    /// The encoding decides exactly what reading every cell directly decides, for random flips
    /// (with the two symmetry flips at 0) at many targets, depths and both readings.
    #[test]
    fn clauses_match_the_cells_read_directly() {
        let mut rnd = xorshift(7);
        let mut seen = [0usize; 2];
        for (m, cells) in [(2u32, 3u32), (2, 4), (3, 3), (3, 4), (3, 5), (4, 5)] {
            for target in ["0.3", "0.45", "0.6", "0.75", "0.9"] {
                let (num, den) = parse_target(target).unwrap();
                for reading in [Reading::Farthest, Reading::Nearest] {
                    let cnf = SequenceCnf::new(m, target, cells, reading).unwrap();
                    for _ in 0..40 {
                        let flips = random_flips(&cnf, &mut rnd);
                        let fast = cnf.admits(&flips);
                        assert_eq!(fast, admits_slow(&cnf, &flips, num, den), "m {m} cells {cells} r {target} {reading:?}");
                        seen[fast as usize] += 1;
                    }
                }
            }
        }
        // Both answers occur, so the comparison is not vacuous.
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    /// Every flip assignment the nearest reading admits is a real sequence whose exact r_k reach
    /// the target (all 2^18 assignments of m = 2, cells 4, both symmetry flips at 0).
    #[test]
    fn nearest_cells_are_a_construction() {
        let mut found = 0;
        for target in ["0.2", "0.4"] {
            let cnf = SequenceCnf::new(2, target, 4, Reading::Nearest).unwrap();
            let nodes = cnf.nodes();
            let free: Vec<usize> = (0..nodes.len()).filter(|&v| !(nodes[v].1 == 0 || (nodes[v].1 == 1 && nodes[v].2 == 0))).collect();
            assert_eq!(free.len(), 18);
            for bits in 0u32..1 << free.len() {
                let mut flips: Vec<i32> = nodes.iter().map(|v| -v.3).collect();
                for (b, &v) in free.iter().enumerate() {
                    if (bits >> b) & 1 == 1 {
                        flips[v] = nodes[v].3;
                    }
                }
                if !cnf.admits(&flips) {
                    continue;
                }
                found += 1;
                let (num, den) = parse_target(target).unwrap();
                for (k, &v) in prefix_quality(&cnf.realize(&flips).unwrap()).iter().enumerate() {
                    // v = d2 2^k = q 4^(31-D) exactly (the centres' differences are multiples of
                    // 2^(32-D)), so r = v √3/2 / 2^64 ≥ num/den  ⇔  3 (q den)^2 ≥ (2 num)^2 2^(4D+4).
                    let q = v >> (2 * (31 - 4));
                    assert!(3 * (q * den as u128).pow(2) >= (2 * num as u128).pow(2) << (4 * 4 + 4), "r {target} k {}", k + 1);
                }
            }
        }
        assert!(found > 0);
    }

    /// Soundness on real sequences: random Owen scrambles of Sobol' (32 digits, the two symmetry
    /// flips at 0) pass the farthest reading at every target up to their own smallest r_k.
    #[test]
    fn real_sequences_are_admitted() {
        let mut rnd = xorshift(3);
        for (m, cells) in [(3u32, 5u32), (4, 6), (5, 7)] {
            for _ in 0..6 {
                let n = 1u32 << m;
                let mut flips = HashMap::new();
                let u: Vec<[u32; 2]> = (0..n).map(|j| [j, sobol_y_digits(j, m)]).collect();
                let pts: Vec<[u32; 2]> = u
                    .iter()
                    .map(|uj| {
                        let mut p = [0u32; 2];
                        for a in 0..2 {
                            for d in 0..32u32 {
                                let pre = (uj[a] as u64 & ((1u64 << d) - 1)) as u32;
                                let f = if d == 0 || (d == 1 && pre == 0) { 0 } else { *flips.entry((a, d, pre)).or_insert_with(|| (rnd() & 1) as u32) };
                                p[a] |= ((((uj[a] as u64 >> d) & 1) as u32) ^ f) << (31 - d);
                            }
                        }
                        p
                    })
                    .collect();
                // The smallest r_k rounded down to 3 decimals, from w = v / 2^40 (rounding down is
                // safe): r = v √3/2 / 2^64 ≥ t/1000  ⇐  3 (1000 w)^2 ≥ (2 t)^2 2^48.
                let t = prefix_quality(&pts)
                    .iter()
                    .map(|&v| (1..1000u128).take_while(|&t| 3 * (1000 * (v >> 40)).pow(2) >= (2 * t).pow(2) << 48).count())
                    .min()
                    .unwrap();
                if t == 0 {
                    continue;
                }
                let target = format!("0.{t:03}");
                let cnf = SequenceCnf::new(m, &target, cells, Reading::Farthest).unwrap();
                let lits = cnf.literals_of(&pts).unwrap();
                assert!(cnf.admits(&lits), "m {m} r {target}");
            }
        }
    }

    /// The lazy build: all pairs added is the whole encoding, clause for clause; and the pairs a
    /// set of flips violates are exactly what decides whether the whole encoding admits them, and
    /// adding just those pairs' clauses rejects the flips.
    #[test]
    fn violated_pairs_decide_what_the_whole_encoding_decides() {
        let mut rnd = xorshift(11);
        let mut seen = [0usize; 2];
        for (m, cells) in [(2u32, 4u32), (3, 4), (3, 5), (4, 5), (4, 6)] {
            for target in ["0.1", "0.2", "0.3", "0.5", "0.7"] {
                for reading in [Reading::Farthest, Reading::Nearest] {
                    let full = SequenceCnf::new(m, target, cells, reading).unwrap();
                    let mut all = SequenceCnf::lazy(m, target, cells, reading).unwrap();
                    for j in 0..1u32 << m {
                        for i in 0..j {
                            all.add_pair(i, j);
                        }
                    }
                    assert_eq!((all.nvars, &all.clauses), (full.nvars, &full.clauses));
                    assert_eq!(all.pairs(), (full.pairs().1, full.pairs().1));
                    for trial in 0..30 {
                        let flips = random_flips(&full, &mut rnd);
                        let bad = full.violated_pairs(&flips).unwrap();
                        assert_eq!(bad.is_empty(), full.admits(&flips), "m {m} cells {cells} r {target} {reading:?}");
                        seen[bad.is_empty() as usize] += 1;
                        let mut some = SequenceCnf::lazy(m, target, cells, reading).unwrap();
                        assert!(some.admits(&flips));
                        for &(i, j) in &bad {
                            some.add_pair(i, j);
                        }
                        assert_eq!(some.admits(&flips), bad.is_empty());
                        // Pair by pair: its clauses alone reject the flips exactly when it is listed.
                        if m <= 3 || trial < 4 {
                            for j in 0..1u32 << m {
                                for i in 0..j {
                                    let mut one = SequenceCnf::lazy(m, target, cells, reading).unwrap();
                                    one.add_pair(i, j);
                                    assert_eq!(one.admits(&flips), !bad.contains(&(i, j)), "pair ({i}, {j})");
                                }
                            }
                        }
                    }
                }
            }
        }
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    /// The whole encoding is the one the proofs were made with: its sizes as the earlier build
    /// (before clauses could be added pair by pair) counted them (BENCHMARKS.md, 2026-12-21).
    #[test]
    fn the_whole_encoding_is_unchanged() {
        for (m, target, cells, nvars, nclauses) in
            [(4u32, "0.8", 5u32, 2583, 15250usize), (4, "0.75", 7, 10575, 225286), (5, "0.7", 6, 10803, 103996), (6, "0.7", 6, 22355, 178764)]
        {
            let cnf = SequenceCnf::new(m, target, cells, Reading::Farthest).unwrap();
            assert_eq!((cnf.nvars, cnf.clauses.iter().filter(|&&l| l == 0).count()), (nvars, nclauses), "m {m} r {target} cells {cells}");
        }
    }

    #[test]
    fn bad_input() {
        assert!(SequenceCnf::new(1, "0.5", 4, Reading::Farthest).is_err());
        assert!(SequenceCnf::new(4, "0.5", 3, Reading::Farthest).is_err());
        assert!(SequenceCnf::new(4, "1.5", 6, Reading::Farthest).is_err());
        let cnf = SequenceCnf::new(2, "0.5", 3, Reading::Farthest).unwrap();
        assert!(cnf.literals_of(&[[0, 0]]).is_err());
    }
}
