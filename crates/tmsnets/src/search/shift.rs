//! Exhaustive search over the permutation (0,m,2)-nets that are invariant under a torus
//! translation, the structure of Part II's odd-m construction (GK08 Eq. (7)).
//!
//! # The family
//!
//! Let a net {(x, y(x))} be invariant under the translation v = (α, β) of Z_n² (n = 2^m). Its
//! group ⟨v⟩ projects injectively to the x axis (y is a function of x), so it is cyclic and
//! contains an element with x-part 2^p, p = the 2-adic valuation of α: WLOG v = (2^p, β). The
//! orbit length is L = 2^(m−p), so L·β ≡ 0 (mod n), i.e. β = b·2^p; and b must be odd: for even
//! b the translate by (L/2)·v = (n/2, b·n/2) ≡ (n/2, 0) would repeat a y value. So every such net
//! is, for some p ∈ 0..m, odd b ∈ [1, 2^(m−p)) and offsets g(d) (d < 2^p),
//!     y(d + t·2^p) = g(d) + t·b·2^p  (mod n),   t = 0..L−1,
//! a union of 2^p orbits ("diagonals"). Part II's odd-m net is p = ⌊m/2⌋, b = 1,
//! g(d) = d − 2^m·φ₂(d). The reflection y → −y maps (p, b) to (p, 2^(m−p) − b) and keeps both the
//! net property and every distance, so b ≤ 2^(m−p−1) suffices.
//!
//! # The search
//!
//! Depth first over d = 0, 1, …, 2^p − 1, choosing g(d) ∈ [0, n); the candidates for g(d) are
//! the y with
//! - **distance**: by invariance, the pairs between orbit d and a placed orbit d' all have the
//!   distance of some pair (representative (d, g(d)), point of orbit d'), so g(d) only has to keep
//!   squared toroidal distance ≥ the floor from the placed points; the pairs inside one orbit
//!   are the multiples t·(2^p, b·2^p), which depend on (p, b) alone and are checked once;
//! - **net**: the L points of the orbit must fall into free cells of every elementary-interval
//!   shape k = 1..m (occupancy tables per shape; shape 0 holds by construction).
//!
//! Branch and bound: a net found raises the floor to its d2 + 1, so the search returns the
//! maximum d2 of the family (p, b) (with the first net attaining it in search order), and proves
//! it when it runs to the end (`complete`). Symmetry: the translation y → y + n/2 keeps the family
//! (p, b), the net property and the distances, so g(0) < n/2.
//! Shards are the values of g(0); they run in parallel and merge in shard order (the result does
//! not depend on the number of threads).

use super::{merge, ShardResult, ShardedSearch, StopToken};
use crate::bits::{cell_id, rev_bits};
use crate::isqrt;
use crate::{bail, mask, Result};

/// The best net of a family search.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShiftResult {
    pub m: u32,
    pub p: u32,
    pub b: u32,
    /// The largest d2 ≥ the floor in the family (None if none reaches the floor).
    pub best: Option<u64>,
    pub y: Vec<u32>,
    pub nodes: u64,
    /// Whether the search ran to the end (else a node limit or a stop cut it short).
    pub complete: bool,
}

/// The shift-invariant family (p, b) for m.
#[derive(Clone, Debug)]
pub struct ShiftSearch {
    pub m: u32,
    pub p: u32,
    pub b: u32,
    n: u32,
    l: u32,
    /// Optionally the low p bits of every offset, g(d) mod 2^p = low[d] (a sub-family).
    low: Option<Vec<u32>>,
    /// At most this many nodes per shard (then the shard is incomplete).
    node_limit: u64,
}

#[inline]
fn tor(a: u32, b: u32, n: u32) -> u64 {
    let d = a.abs_diff(b);
    d.min(n - d) as u64
}

struct State<'a> {
    s: &'a ShiftSearch,
    y: Vec<u32>,
    /// occ[k][cell]: cell of shape k (1..=m) occupied.
    occ: Vec<Vec<bool>>,
    floor: u64,
    best: Option<u64>,
    best_y: Vec<u32>,
    nodes: u64,
    limit: u64,
    stop: &'a StopToken,
    aborted: bool,
    scratch: Vec<bool>,
}

impl ShiftSearch {
    pub fn new(m: u32, p: u32, b: u32) -> Result<ShiftSearch> {
        if !(2..=20).contains(&m) {
            bail!("the shift-invariant search needs 2 ≤ m ≤ 20, got m = {m}");
        }
        if p >= m {
            bail!("p must be below m = {m}, got {p}");
        }
        if b.is_multiple_of(2) || b >= 1 << (m - p) {
            bail!("b must be odd and below 2^(m-p) = {}, got {b}", 1u32 << (m - p));
        }
        Ok(ShiftSearch { m, p, b, n: 1 << m, l: 1 << (m - p), low: None, node_limit: u64::MAX })
    }

    /// The sub-family with g(d) mod 2^p = low[d] fixed (the orbits' y residues mod 2^p; `low` must
    /// be a permutation of 0..2^p for the net to be one).
    pub fn with_low(mut self, low: Vec<u32>) -> Result<ShiftSearch> {
        if low.len() != 1 << self.p || low.iter().any(|&v| v >> self.p != 0) {
            bail!("low must hold 2^p values below 2^p");
        }
        self.low = Some(low);
        Ok(self)
    }

    #[inline]
    fn allowed(&self, d: u32, g: u32) -> bool {
        self.low.as_ref().is_none_or(|l| g & mask(self.p) == l[d as usize])
    }

    /// The odd b in 1..=2^(m−p−1) (the others are reflections), or [1] when m − p = 1.
    pub fn b_values(m: u32, p: u32) -> Vec<u32> {
        let half = (1u32 << (m - p)) >> 1;
        (1..=half.max(1)).step_by(2).collect()
    }

    /// The smallest squared toroidal distance inside one orbit, t·(2^p, b·2^p) for t = 1..L−1.
    pub fn orbit_d2(&self) -> u64 {
        let (n, p) = (self.n, self.p);
        (1..self.l)
            .map(|t| {
                let dx = tor(0, t << p, n);
                let dy = tor(0, ((t as u64 * self.b as u64) << p) as u32 & (n - 1), n);
                dx * dx + dy * dy
            })
            .min()
            .unwrap_or(u64::MAX)
    }

    /// The net y from the offsets g (one per orbit).
    pub fn net(&self, g: &[u32]) -> Vec<u32> {
        let (n, p) = (self.n, self.p);
        let mut y = vec![0u32; n as usize];
        for (d, &g0) in g.iter().enumerate() {
            for t in 0..self.l {
                let x = d as u32 + (t << p);
                y[x as usize] = (g0 as u64 + ((t as u64 * self.b as u64) << p)) as u32 & (n - 1);
            }
        }
        y
    }

    /// Search the family for nets with d2 ≥ floor; at most `node_limit` nodes per shard. The
    /// shards (the values of g(0)) merge in shard order: `y` is the first net attaining the best.
    pub fn run(&self, floor: u64, node_limit: u64, stop: &StopToken) -> ShiftResult {
        let mut out = ShiftResult { m: self.m, p: self.p, b: self.b, best: None, y: Vec::new(), nodes: 0, complete: true };
        if self.orbit_d2() < floor {
            return out; // every net of the family has a pair this close
        }
        let s = ShiftSearch { node_limit, ..self.clone() };
        let r = merge(&s.run_shards(&s.shards(1), floor, stop));
        out.best = r.best;
        out.y = r.optima.into_iter().next().unwrap_or_default();
        out.nodes = r.stats.nodes;
        out.complete = r.complete;
        out
    }
}

impl ShardedSearch for ShiftSearch {
    /// The net as y values.
    type Optimum = Vec<u32>;

    /// The shards are the values of g(0) (below n/2, by the symmetry); deeper nodes are not shards.
    fn children(&self, prefix: &[u32]) -> Vec<u32> {
        if prefix.is_empty() {
            (0..self.n / 2).filter(|&g| self.allowed(0, g)).collect()
        } else {
            Vec::new()
        }
    }

    fn max_depth(&self) -> usize {
        1
    }

    /// The best net (a single optimum: the floor rises above each net found) below g(0) = prefix[0].
    fn run_shard(&self, prefix: &[u32], floor: u64, stop: &StopToken) -> ShardResult<Vec<u32>> {
        let &[g0] = prefix else {
            return merge(&self.run_shards(&self.shards(1), floor, stop));
        };
        let m = self.m;
        let mut st = State {
            s: self,
            y: vec![u32::MAX; self.n as usize],
            occ: (0..=m).map(|k| if k == 0 { Vec::new() } else { vec![false; self.n as usize] }).collect(),
            floor,
            best: None,
            best_y: Vec::new(),
            nodes: 0,
            limit: self.node_limit,
            stop,
            aborted: false,
            scratch: vec![false; self.n as usize],
        };
        if st.place(0, g0) {
            st.dfs(1);
        }
        let mut res = ShardResult::new();
        if let Some(d2) = st.best {
            res.offer(d2, || st.best_y);
        }
        res.stats.nodes = st.nodes;
        res.complete = !st.aborted;
        res
    }
}

impl State<'_> {
    /// Place orbit d with offset g if its points fall into free cells of every shape; false (and
    /// nothing placed) otherwise.
    fn place(&mut self, d: u32, g: u32) -> bool {
        let (m, n, p, b) = (self.s.m, self.s.n, self.s.p, self.s.b as u64);
        let mut t = 0;
        while t < self.s.l {
            let x = d + (t << p);
            let y = (g as u64 + ((t as u64 * b) << p)) as u32 & (n - 1);
            if (1..=m).any(|k| self.occ[k as usize][cell_id(x, y, m, k) as usize]) {
                break;
            }
            for k in 1..=m {
                self.occ[k as usize][cell_id(x, y, m, k) as usize] = true;
            }
            self.y[x as usize] = y;
            t += 1;
        }
        if t == self.s.l {
            return true;
        }
        self.unplace_first(d, t);
        false
    }

    /// Remove the first `count` points of orbit d.
    fn unplace_first(&mut self, d: u32, count: u32) {
        let (m, p) = (self.s.m, self.s.p);
        for t in 0..count {
            let x = d + (t << p);
            let y = self.y[x as usize];
            for k in 1..=m {
                self.occ[k as usize][cell_id(x, y, m, k) as usize] = false;
            }
            self.y[x as usize] = u32::MAX;
        }
    }

    /// The minimum squared distance of (x, y) to the placed points.
    fn nearest(&self, x: u32, y: u32) -> u64 {
        let n = self.s.n;
        let mut best = u64::MAX;
        for (xx, &yy) in self.y.iter().enumerate() {
            if yy != u32::MAX && xx as u32 != x {
                let dx = tor(xx as u32, x, n);
                let dy = tor(yy, y, n);
                best = best.min(dx * dx + dy * dy);
            }
        }
        best
    }

    fn dfs(&mut self, d: u32) {
        self.nodes += 1;
        if self.nodes > self.limit || (self.nodes & 1023 == 0 && self.stop.is_stopped()) {
            self.aborted = true;
            return;
        }
        let s = self.s;
        let n = s.n;
        if d == 1 << s.p {
            // A complete net: its d2 is the smallest representative distance (≥ floor by construction).
            let d2 = (0..1u32 << s.p).map(|e| self.nearest(e, self.y[e as usize])).min().unwrap().min(s.orbit_d2());
            debug_assert!(d2 >= self.floor);
            self.best = Some(d2);
            self.best_y.clone_from(&self.y);
            self.floor = d2 + 1;
            return;
        }
        // Forbidden y in column d: within distance < floor of a placed point.
        let floor = self.floor;
        let reach = isqrt(floor - 1);
        let mut forbid = std::mem::take(&mut self.scratch);
        forbid.iter_mut().for_each(|f| *f = false);
        let r = reach.min(n as u64 / 2) as i64;
        for off in -r..=r {
            let xx = (d as i64 + off).rem_euclid(n as i64) as u32;
            let yy = self.y[xx as usize];
            if yy == u32::MAX || xx == d {
                continue;
            }
            let dx = tor(xx, d, n);
            if dx * dx >= floor {
                continue;
            }
            let h = isqrt(floor - 1 - dx * dx) as i64; // |dy| ≤ h is too close
            if 2 * h + 1 >= n as i64 {
                forbid.iter_mut().for_each(|f| *f = true);
                break;
            }
            for dy in -h..=h {
                forbid[(yy as i64 + dy).rem_euclid(n as i64) as usize] = true;
            }
        }
        // y values already used are excluded by the shape-m table inside `place`.
        let cands: Vec<u32> = (0..n).filter(|&v| !forbid[v as usize] && s.allowed(d, v)).collect();
        self.scratch = forbid;
        for g in cands {
            if self.aborted {
                return;
            }
            // The floor may have risen since the list was made.
            if self.floor > floor && self.nearest(d, g) < self.floor {
                continue;
            }
            if self.place(d, g) {
                self.dfs(d + 1);
                self.unplace_first(d, s.l);
            }
        }
    }
}

/// A closed form read off the optima of the sub-family p = (m−1)/2, b = 2^p + 1,
/// g(d) ≡ d ^ 1 (mod 2^p), found by [`ShiftSearch`] for m = 7..15 (odd m): the orbit offsets
///     g(d) = ((2·rev_p(d) + [d ≥ 2^p − 2]·2^p) mod 2^(p+1))·2^p + (d ^ 1),
/// i.e. y(d + t·2^p) = g(d) + t·(2^p + 1)·2^p (mod 2^m). For odd m ≥ 11 it is a (0,m,2)-net with
/// d2 = 2^m + 2 (checked for m = 11..23), two more than Part II's 2^m; its nearest neighbours are
/// the vectors (2^p ± 1, 2^p ∓ 1)-like pairs of the near-square lattice. (For m = 7, 9 this
/// formula gives less; the searches reach 130 and 514 there.) None for even m or m < 3.
pub fn odd_construction(m: u32) -> Option<Vec<u32>> {
    if m.is_multiple_of(2) || !(3..=31).contains(&m) {
        return None;
    }
    let p = (m - 1) / 2;
    let (n, l) = (1u64 << m, 1u64 << (m - p));
    let b = (1u64 << p) + 1;
    let mut y = vec![0u32; n as usize];
    for d in 0..1u64 << p {
        let bump = if d >= (1 << p) - 2 { 1u64 << p } else { 0 };
        let hi = (2 * rev_bits(d as u32, p) as u64 + bump) % l;
        let g = (hi << p) | (d ^ 1);
        for t in 0..l {
            y[(d + (t << p)) as usize] = ((g + ((t * b) << p)) % n) as u32;
        }
    }
    Some(y)
}

/// Search every family (p, b) of m in turn (p = 0..m−1, b odd ≤ 2^(m−p−1)) with the floor raised
/// by each result; returns the results with nets, best last.
pub fn search_all(m: u32, floor: u64, node_limit: u64, stop: &StopToken) -> Result<Vec<ShiftResult>> {
    let mut floor = floor;
    let mut out = Vec::new();
    for p in 0..m {
        for b in ShiftSearch::b_values(m, p) {
            let s = ShiftSearch::new(m, p, b)?;
            let r = s.run(floor, node_limit, stop);
            if let Some(d2) = r.best {
                floor = d2 + 1;
            }
            out.push(r);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::gk08::gk08_permutation;
    use crate::distance::min_distance2;
    use crate::net::permutation_points;
    use crate::quality::point_set_t;

    fn d2_of(y: &[u32], m: u32) -> u64 {
        min_distance2(&permutation_points(y), 2, m, true).unwrap().d2
    }

    #[test]
    fn part2_odd_nets_are_in_the_family() {
        for m in [3u32, 5, 7, 9] {
            let f = m / 2;
            let s = ShiftSearch::new(m, f, 1).unwrap();
            let y = gk08_permutation(m);
            let g: Vec<u32> = (0..1u32 << f).map(|d| y[d as usize]).collect();
            assert_eq!(s.net(&g), y, "m={m}");
        }
    }

    #[test]
    fn found_nets_are_nets_with_their_d2() {
        let stop = StopToken::new();
        for m in 3..=6u32 {
            for p in 1..m {
                for b in ShiftSearch::b_values(m, p) {
                    let s = ShiftSearch::new(m, p, b).unwrap();
                    let r = s.run(1, 2_000, &stop);
                    if let Some(d2) = r.best {
                        assert_eq!(point_set_t(&permutation_points(&r.y), 2, m).unwrap(), 0, "m={m} p={p} b={b}");
                        assert_eq!(d2_of(&r.y, m), d2, "m={m} p={p} b={b}");
                    }
                }
            }
        }
    }

    #[test]
    fn family_maximum_is_exact_small_m() {
        // Brute force over every g for a tiny family: the search's maximum is the true one.
        let stop = StopToken::new();
        for (m, p, b) in [(4u32, 2u32, 1u32), (4, 2, 3), (5, 2, 1), (5, 2, 3), (4, 1, 1), (4, 1, 3)] {
            let s = ShiftSearch::new(m, p, b).unwrap();
            let r = s.run(1, u64::MAX, &stop);
            assert!(r.complete);
            let n = 1u64 << m;
            let orbits = 1usize << p;
            let mut best = None;
            let mut g = vec![0u32; orbits];
            let total = n.pow(orbits as u32);
            for code in 0..total {
                let mut c = code;
                for v in g.iter_mut() {
                    *v = (c % n) as u32;
                    c /= n;
                }
                let y = s.net(&g);
                if crate::search::anneal::check_net(&y, m).is_ok() {
                    let d2 = d2_of(&y, m);
                    best = best.max(Some(d2));
                }
            }
            assert_eq!(r.best, best, "m={m} p={p} b={b}");
        }
    }

    #[test]
    fn odd_construction_beats_part2() {
        for m in [11u32, 13, 15] {
            let y = odd_construction(m).unwrap();
            assert_eq!(point_set_t(&permutation_points(&y), 2, m).unwrap(), 0, "m={m}");
            assert_eq!(d2_of(&y, m), (1 << m) + 2, "m={m}");
        }
        for m in [17u32, 19] {
            let y = odd_construction(m).unwrap();
            crate::search::anneal::check_net(&y, m).unwrap();
            assert_eq!(d2_of(&y, m), (1 << m) + 2, "m={m}");
        }
        assert!(odd_construction(12).is_none());
    }

    #[test]
    fn sub_family_search_finds_2m_plus_2() {
        // m = 11: the sub-family p = 5, b = 33, g(d) ≡ d ^ 1 holds nets with d2 = 2050 and none better.
        let stop = StopToken::new();
        for m in [7u32, 9, 11] {
            let p = (m - 1) / 2;
            let s = ShiftSearch::new(m, p, (1 << p) + 1).unwrap().with_low((0..1u32 << p).map(|d| d ^ 1).collect()).unwrap();
            let r = s.run((1 << m) + 1, u64::MAX, &stop);
            assert!(r.complete);
            assert_eq!(r.best, Some((1 << m) + 2), "m={m}");
            assert_eq!(point_set_t(&permutation_points(&r.y), 2, m).unwrap(), 0);
            assert_eq!(d2_of(&r.y, m), (1 << m) + 2);
        }
    }

    #[test]
    fn part2_odd_m_is_reached() {
        let stop = StopToken::new();
        let s = ShiftSearch::new(7, 3, 1).unwrap();
        let r = s.run(128, u64::MAX, &stop);
        assert!(r.best.unwrap() >= 128);
    }
}
