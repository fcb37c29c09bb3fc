//! Exact minimum distance of integer point sets in s = 2 or 3 dimensions, toroidal or Euclidean,
//! in O(n) with a grid (the paper's Sect. 3.1, generalised to any point set).
//!
//! Points are sorted into a regular grid of G^s cells of side `side` = 2^m / G, with G^s ≈ n (for
//! a (0,m,2)-net with even m: one point per cell; odd m: two). Pairs are examined ring by ring:
//! ring r holds the pairs whose cells are r apart in Chebyshev distance (on the torus, the shorter
//! way round). A pair in ring r ≥ 1 differs by at least (r−1)·side+1 along some axis, so once the
//! best d2 found is below ((r)·side+1)^2 no pair in ring r+1 or further can reach it. Because the
//! densest packing bounds the minimum distance by about 1.07·side, the loop stops after ring 1 or 2
//! on any input; it is still correct if it has to go further.

use crate::{bail, check_m, Result};
use rayon::prelude::*;

mod single2;

/// An integer coordinate of any width, read in place (no copy to u32 first): `wide` is the value
/// as u64 with negatives sign-extended (so they fail the grid check), `narrow` the value as u32
/// once the check has passed.
pub trait Coord: Copy + Send + Sync + std::fmt::Display + 'static {
    fn wide(self) -> u64;
    fn narrow(self) -> u32;
}

macro_rules! coord {
    ($($t:ty => $via:ty),*) => {$(
        impl Coord for $t {
            #[inline(always)]
            fn wide(self) -> u64 {
                self as $via as u64
            }
            #[inline(always)]
            fn narrow(self) -> u32 {
                self as u32
            }
        }
    )*};
}
coord!(u8 => u64, u16 => u64, u32 => u64, u64 => u64, i8 => i64, i16 => i64, i32 => i64, i64 => i64);

/// The minimum squared distance, how many unordered pairs attain it, and the first such pair
/// (smallest (i, j) with i < j).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MinDist {
    pub d2: u64,
    pub count: u64,
    pub pair: (usize, usize),
}

impl MinDist {
    const NONE: MinDist = MinDist { d2: u64::MAX, count: 0, pair: (usize::MAX, usize::MAX) };

    #[inline]
    fn offer(&mut self, d2: u64, i: usize, j: usize) {
        let pair = if i < j { (i, j) } else { (j, i) };
        if d2 < self.d2 {
            *self = MinDist { d2, count: 1, pair };
        } else if d2 == self.d2 {
            self.count += 1;
            if pair < self.pair {
                self.pair = pair;
            }
        }
    }

    fn merge(mut self, o: MinDist) -> MinDist {
        if o.d2 < self.d2 {
            return o;
        }
        if o.d2 == self.d2 {
            self.count += o.count;
            self.pair = self.pair.min(o.pair);
        }
        self
    }
}

/// Squared distance between two points, per axis the shorter way round on the torus if asked.
#[inline]
pub fn dist2(a: &[u32], b: &[u32], m: u32, torus: bool) -> u64 {
    let n = 1u64 << m;
    a.iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = (x as i64 - y as i64).unsigned_abs();
            let d = if torus { d.min(n - d) } else { d };
            d * d
        })
        .sum()
}

/// Brute force over all pairs: the slow, obviously correct reference.
pub fn min_distance2_brute(points: &[u32], s: usize, m: u32, torus: bool) -> MinDist {
    let n = points.len() / s;
    let mut best = MinDist::NONE;
    for i in 0..n {
        for j in i + 1..n {
            best.offer(dist2(&points[i * s..(i + 1) * s], &points[j * s..(j + 1) * s], m, torus), i, j);
        }
    }
    best
}

fn check_points<T: Coord>(points: &[T], s: usize, m: u32, torus: bool) -> Result<usize> {
    check_m(m)?;
    if s != 2 && s != 3 {
        bail!("minimum distance is implemented for s = 2 and s = 3, got s = {s}");
    }
    if !points.len().is_multiple_of(s) {
        bail!("{} coordinates do not make whole {s}-dimensional points", points.len());
    }
    if m == 32 && !torus {
        bail!("Euclidean d2 on the 2^32 grid does not fit in 64 bits; use m ≤ 31");
    }
    let n = points.len() / s;
    if n < 2 {
        bail!("minimum distance needs at least 2 points, got {n}");
    }
    Ok(n)
}

/// Every coordinate on the 2^m grid: one vectorisable OR over all of them; the offending value is
/// looked up only on error.
fn check_grid<T: Coord>(points: &[T], m: u32) -> Result<()> {
    let all = points.par_iter().with_min_len(1 << 16).fold(|| 0u64, |a, &v| a | v.wide()).reduce(|| 0, |a, b| a | b);
    if all >> m != 0 {
        let v = points.iter().find(|&&v| v.wide() >> m != 0).unwrap();
        bail!("coordinate {v} is off the 2^{m} grid");
    }
    Ok(())
}

/// The grid: cells of side 2^(m−b) along each axis, G = 2^b per axis; points listed by cell.
struct Grid {
    s: usize,
    b: u32,
    g: i64,
    start: Vec<u32>,
    /// Original index of the k-th point in cell order.
    order: Vec<u32>,
    /// Coordinates in cell order, so that neighbouring cells are close in memory.
    sorted: Vec<u32>,
    /// Every cell holds exactly one point (cell c holds sorted point c).
    single: bool,
}

impl Grid {
    fn new<T: Coord>(points: &[T], s: usize, m: u32) -> Grid {
        let n = points.len() / s;
        // b = floor(log2(n) / s): about one point per cell, never finer than the grid itself.
        let b = ((63 - (n as u64).leading_zeros()) / s as u32).min(m);
        let g = 1i64 << b;
        let cells = 1usize << (b as usize * s);
        let shift = m - b;
        let ids: Vec<u32> = points
            .par_chunks_exact(s)
            .with_min_len(4096)
            .map(|p| p.iter().fold(0u32, |acc, &x| (acc << b) | (x.narrow() >> shift)))
            .collect();
        if cells == n && s == 3 {
            if let Some(grid) = Self::one_per_cell(points, s, b, g, &ids) {
                return grid;
            }
        }
        // Counting sort of the points by cell.
        let mut start = vec![0u32; cells + 1];
        for &c in &ids {
            start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start[..cells].to_vec();
        let mut order = vec![0u32; n];
        let mut sorted = vec![0u32; n * s];
        for (i, &c) in ids.iter().enumerate() {
            let k = fill[c as usize] as usize;
            fill[c as usize] += 1;
            order[k] = i as u32;
            for (d, &x) in sorted[k * s..k * s + s].iter_mut().zip(&points[i * s..i * s + s]) {
                *d = x.narrow();
            }
        }
        Grid { s, b, g, start, order, sorted, single: false }
    }

    /// As many cells as points (a (0,m,2)-net with even m, say): if no two points share a cell,
    /// every cell holds exactly one (pigeonhole) and the grid is a parallel scatter; None otherwise.
    fn one_per_cell<T: Coord>(points: &[T], s: usize, b: u32, g: i64, ids: &[u32]) -> Option<Grid> {
        use std::sync::atomic::{AtomicBool, AtomicU32, Ordering::Relaxed};
        let n = ids.len();
        let slot: Vec<AtomicU32> = (0..n).map(|_| AtomicU32::new(u32::MAX)).collect();
        let clash = AtomicBool::new(false);
        ids.par_iter().enumerate().with_min_len(4096).for_each(|(i, &c)| {
            if slot[c as usize].compare_exchange(u32::MAX, i as u32, Relaxed, Relaxed).is_err() {
                clash.store(true, Relaxed);
            }
        });
        if clash.load(Relaxed) {
            return None;
        }
        let order: Vec<u32> = slot.into_iter().map(|a| a.into_inner()).collect();
        let mut sorted = vec![0u32; n * s];
        sorted.par_chunks_exact_mut(s).zip(order.par_iter()).with_min_len(4096).for_each(|(dst, &i)| {
            for (d, &x) in dst.iter_mut().zip(&points[i as usize * s..i as usize * s + s]) {
                *d = x.narrow();
            }
        });
        Some(Grid { s, b, g, start: Vec::new(), order, sorted, single: true })
    }

    fn members(&self, cell: usize) -> std::ops::Range<usize> {
        if self.single {
            return cell..cell + 1;
        }
        self.start[cell] as usize..self.start[cell + 1] as usize
    }

    #[inline]
    fn point(&self, k: usize) -> &[u32] {
        &self.sorted[k * self.s..k * self.s + self.s]
    }

    /// Offer the pair of cell-order positions (a, b) to `acc`.
    #[inline]
    fn offer(&self, acc: &mut MinDist, a: usize, b: usize, m: u32, torus: bool) {
        let d2 = dist2(self.point(a), self.point(b), m, torus);
        if d2 <= acc.d2 {
            acc.offer(d2, self.order[a] as usize, self.order[b] as usize);
        }
    }

    fn coords(&self, cell: usize) -> [i64; 3] {
        let mut c = [0i64; 3];
        for (a, ca) in c.iter_mut().enumerate().take(self.s) {
            *ca = ((cell >> (self.b as usize * (self.s - 1 - a))) as i64) & (self.g - 1);
        }
        c
    }

    fn id(&self, c: &[i64; 3]) -> usize {
        (0..self.s).fold(0usize, |acc, a| (acc << self.b) | c[a] as usize)
    }
}

/// The exact minimum squared distance of `points` (row-major, s = 2 or 3, integers < 2^m of
/// any width, read in place), toroidal or Euclidean; duplicates give d2 = 0.
pub fn min_distance2<T: Coord>(points: &[T], s: usize, m: u32, torus: bool) -> Result<MinDist> {
    let n = check_points(points, s, m, torus)?;
    // The one-point-per-cell fast path checks the grid as it reads the points (Some only if all
    // are on it); every other path checks first.
    if s == 2 && n > 64 {
        if let Some(best) = single2::min_distance2(points, m, torus) {
            return Ok(best);
        }
    }
    check_grid(points, m)?;
    if n <= 64 {
        let small: Vec<u32> = points.iter().map(|v| v.narrow()).collect();
        return Ok(min_distance2_brute(&small, s, m, torus));
    }
    let grid = Grid::new(points, s, m);
    let side = 1u64 << (m - grid.b);
    let g = grid.g;
    // The farthest ring: half way round on the torus, across the grid otherwise.
    let max_ring = if torus { g / 2 } else { g - 1 };
    let cells = 1usize << (grid.b as usize * s);
    let mut best = MinDist::NONE;
    let mut first_ring = 0;
    if g >= 3 {
        // Rings 0 and 1 in one pass over the cells, each neighbouring cell pair once (forward
        // offsets; with G ≥ 3 an offset and its negative lead to different cells).
        best = near_pass(&grid, m, torus);
        first_ring = 2;
        if best.d2 < (side + 1).pow(2) {
            return Ok(best);
        }
    }
    for r in first_ring..=max_ring {
        let offsets = ring_offsets(r, s, g, torus);
        let ring = (0..cells)
            .into_par_iter()
            .with_min_len(256)
            .fold(
                || MinDist::NONE,
                |mut acc, cell| {
                    let here = grid.members(cell);
                    if here.is_empty() {
                        return acc;
                    }
                    let c = grid.coords(cell);
                    if r == 0 {
                        for a in here.clone() {
                            for b in a + 1..here.end {
                                grid.offer(&mut acc, a, b, m, torus);
                            }
                        }
                        return acc;
                    }
                    for o in &offsets {
                        let mut nb = [0i64; 3];
                        let mut inside = true;
                        for a in 0..s {
                            let v = c[a] + o[a];
                            nb[a] = if torus { v & (g - 1) } else { v };
                            inside &= (0..g).contains(&nb[a]);
                        }
                        if !inside {
                            continue;
                        }
                        let other = grid.id(&nb);
                        // Each unordered pair of cells once: from the smaller cell id.
                        if other <= cell {
                            continue;
                        }
                        for a in here.clone() {
                            for b in grid.members(other) {
                                grid.offer(&mut acc, a, b, m, torus);
                            }
                        }
                    }
                    acc
                },
            )
            .reduce(|| MinDist::NONE, MinDist::merge);
        best = best.merge(ring);
        // No pair in ring r+1 or beyond is closer than r·side + 1 along some axis.
        let bound = (r as u64 * side + 1).pow(2);
        if best.d2 < bound {
            break;
        }
    }
    Ok(best)
}

/// Offsets to half of the 3^s − 1 neighbouring cells: the other half is reached from the other side.
const FORWARD2: [[i64; 3]; 4] = [[0, 1, 0], [1, -1, 0], [1, 0, 0], [1, 1, 0]];
const FORWARD3: [[i64; 3]; 13] = [
    [0, 0, 1],
    [0, 1, -1],
    [0, 1, 0],
    [0, 1, 1],
    [1, -1, -1],
    [1, -1, 0],
    [1, -1, 1],
    [1, 0, -1],
    [1, 0, 0],
    [1, 0, 1],
    [1, 1, -1],
    [1, 1, 0],
    [1, 1, 1],
];

/// `near_pass` for s = 2, written out: the hot loop of every 2-D distance.
fn near_pass2(grid: &Grid, m: u32, torus: bool) -> MinDist {
    let b = grid.b as usize;
    let g = grid.g as usize;
    let gm = g - 1;
    let n = 1i64 << m;
    let pts = &grid.sorted;
    let d2 = |a: usize, c: usize| -> u64 {
        let mut dx = (pts[2 * a] as i64 - pts[2 * c] as i64).abs();
        let mut dy = (pts[2 * a + 1] as i64 - pts[2 * c + 1] as i64).abs();
        if torus {
            dx = dx.min(n - dx);
            dy = dy.min(n - dy);
        }
        (dx * dx + dy * dy) as u64
    };
    (0..g)
        .into_par_iter()
        .fold(
            || MinDist::NONE,
            |mut acc, c0| {
                let up = if c0 + 1 < g { Some(c0 + 1) } else if torus { Some(0) } else { None };
                for c1 in 0..g {
                    let cell = (c0 << b) | c1;
                    let (lo, hi) = (grid.start[cell] as usize, grid.start[cell + 1] as usize);
                    if lo == hi {
                        continue;
                    }
                    let visit = |other: usize, acc: &mut MinDist| {
                        let (olo, ohi) = (grid.start[other] as usize, grid.start[other + 1] as usize);
                        for a in lo..hi {
                            for c in olo..ohi {
                                let d = d2(a, c);
                                if d <= acc.d2 {
                                    acc.offer(d, grid.order[a] as usize, grid.order[c] as usize);
                                }
                            }
                        }
                    };
                    for a in lo..hi {
                        for c in a + 1..hi {
                            let d = d2(a, c);
                            if d <= acc.d2 {
                                acc.offer(d, grid.order[a] as usize, grid.order[c] as usize);
                            }
                        }
                    }
                    // Forward neighbours: (0, +1), (+1, -1), (+1, 0), (+1, +1).
                    let right = if c1 + 1 < g { Some(c1 + 1) } else if torus { Some(0) } else { None };
                    let left = if c1 > 0 { Some(c1 - 1) } else if torus { Some(gm) } else { None };
                    if let Some(r) = right {
                        visit((c0 << b) | r, &mut acc);
                    }
                    if let Some(u) = up {
                        if let Some(l) = left {
                            visit((u << b) | l, &mut acc);
                        }
                        visit((u << b) | c1, &mut acc);
                        if let Some(r) = right {
                            visit((u << b) | r, &mut acc);
                        }
                    }
                }
                acc
            },
        )
        .reduce(|| MinDist::NONE, MinDist::merge)
}

/// Pairs in the same cell and in neighbouring cells (rings 0 and 1), rows of cells in parallel.
fn near_pass(grid: &Grid, m: u32, torus: bool) -> MinDist {
    let s = grid.s;
    if s == 2 {
        return near_pass2(grid, m, torus);
    }
    let g = grid.g;
    let b = grid.b;
    let offsets: &[[i64; 3]] = if s == 2 { &FORWARD2 } else { &FORWARD3 };
    // One task per slab of cells sharing the first coordinate.
    let slab = 1usize << (b as usize * (s - 1));
    (0..g as usize)
        .into_par_iter()
        .fold(
            || MinDist::NONE,
            |mut acc, c0| {
                for rest in 0..slab {
                    let cell = c0 * slab + rest;
                    let here = grid.members(cell);
                    if here.is_empty() {
                        continue;
                    }
                    for a in here.clone() {
                        for bb in a + 1..here.end {
                            grid.offer(&mut acc, a, bb, m, torus);
                        }
                    }
                    let c = grid.coords(cell);
                    'offsets: for o in offsets {
                        let mut other = 0usize;
                        for ax in 0..s {
                            let mut v = c[ax] + o[ax];
                            if torus {
                                v &= g - 1;
                            } else if v < 0 || v >= g {
                                continue 'offsets;
                            }
                            other = (other << b) | v as usize;
                        }
                        for a in here.clone() {
                            for bb in grid.members(other) {
                                grid.offer(&mut acc, a, bb, m, torus);
                            }
                        }
                    }
                }
                acc
            },
        )
        .reduce(|| MinDist::NONE, MinDist::merge)
}

/// The cell offsets at Chebyshev distance exactly r that lead to distinct cells. On the torus an
/// offset is taken modulo G and only the representative with the shortest wrap is kept, so no
/// cell appears twice even when the grid is small.
fn ring_offsets(r: i64, s: usize, g: i64, torus: bool) -> Vec<[i64; 3]> {
    // Per axis, the offsets to consider: on the torus each residue class once, in -(g/2)..
    let axis: Vec<i64> = if torus {
        let lo = -((g - 1) / 2);
        (lo..lo + g).filter(|o| o.abs() <= r).collect()
    } else {
        (-r..=r).collect()
    };
    let mut out = Vec::new();
    let mut o = [0i64; 3];
    fn rec(a: usize, s: usize, r: i64, axis: &[i64], o: &mut [i64; 3], out: &mut Vec<[i64; 3]>) {
        if a == s {
            if (0..s).map(|k| o[k].abs()).max().unwrap_or(0) == r {
                out.push(*o);
            }
            return;
        }
        for &v in axis {
            o[a] = v;
            rec(a + 1, s, r, axis, o, out);
        }
        o[a] = 0;
    }
    rec(0, s, r, &axis, &mut o, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        #[test]
        fn grid_matches_brute_force(m in 1u32..=12, s in 2usize..=3, n in 2usize..400, seed in any::<u64>(),
                                    torus in any::<bool>(), cluster in 0u32..4) {
            let mut rng = crate::bits::SplitMix64(seed);
            let mut rnd = || rng.next_u32();
            // `cluster` squeezes the coordinates into a corner: sparse, clustered and duplicate-heavy sets.
            let pts: Vec<u32> = (0..n * s).map(|_| (rnd() & crate::mask(m)) >> cluster.min(m)).collect();
            let fast = min_distance2(&pts, s, m, torus).unwrap();
            let slow = min_distance2_brute(&pts, s, m, torus);
            prop_assert_eq!(fast, slow);
        }

        /// Every integer width gives the u32 answer; negative or too large values are errors.
        #[test]
        fn any_width_reads_the_same_points(m in 4u32..=12, n in 2usize..300, seed in any::<u64>(), torus in any::<bool>()) {
            let mut rng = crate::bits::SplitMix64(seed);
            let mut rnd = || rng.next_u32();
            let pts: Vec<u32> = (0..n * 2).map(|_| rnd() & crate::mask(m)).collect();
            let want = min_distance2(&pts, 2, m, torus).unwrap();
            let wide: Vec<i64> = pts.iter().map(|&v| v as i64).collect();
            prop_assert_eq!(min_distance2(&wide, 2, m, torus).unwrap(), want);
            let w64: Vec<u64> = pts.iter().map(|&v| v as u64).collect();
            prop_assert_eq!(min_distance2(&w64, 2, m, torus).unwrap(), want);
            let w16: Vec<u16> = pts.iter().map(|&v| v as u16).collect();
            prop_assert_eq!(min_distance2(&w16, 2, m, torus).unwrap(), want);
            let w32: Vec<i32> = pts.iter().map(|&v| v as i32).collect();
            prop_assert_eq!(min_distance2(&w32, 2, m, torus).unwrap(), want);
            let mut bad = wide.clone();
            bad[n] = -1;
            prop_assert!(min_distance2(&bad, 2, m, torus).is_err());
            bad[n] = 1 << 32;
            prop_assert!(min_distance2(&bad, 2, m, torus).is_err());
        }
    }

    #[test]
    fn two_far_points() {
        // Only ring search far out finds these (n is small: brute force), and a large sparse set.
        let mut pts = vec![0u32, 0];
        for i in 1..100u32 {
            pts.extend([i * 40, 1000]);
        }
        for torus in [false, true] {
            assert_eq!(min_distance2(&pts, 2, 12, torus).unwrap(), min_distance2_brute(&pts, 2, 12, torus));
        }
    }

    #[test]
    fn bad_input() {
        assert!(min_distance2(&[0, 0, 1], 2, 4, true).is_err());
        assert!(min_distance2(&[0, 0], 2, 4, true).is_err());
        assert!(min_distance2(&[0, 0, 16, 0], 2, 4, true).is_err());
        assert!(min_distance2(&[0, 0, 1, 0], 4, 4, true).is_err());
        assert!(min_distance2(&[0, 0, 1, 0], 2, 0, true).is_err());
    }
}
