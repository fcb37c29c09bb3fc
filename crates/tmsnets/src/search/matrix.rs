//! Exhaustive search over generator matrices C2 (C1 = J fixed, the paper's eq. 2), row by row,
//! with branch and bound on the toroidal minimum distance.
//!
//! With C1 = J point i is (i, y(i)), and row k of C2 gives digit k+1 of every y: once rows 0..k−1
//! are fixed, the top k bits of every y are known, so y(i) lies in a known cell of height
//! w = 2^(m−k). For a pair at toroidal x-distance dx whose cells are c apart (the shorter way round),
//! the largest possible toroidal dy is min(n/2, (c+1)·w − 1); if dx² + that² is below the floor for
//! some pair, no completion of the prefix reaches the floor and the subtree is cut. Ties with the
//! floor are kept, so that every optimum is found.
//!
//! Three row spaces:
//! - `T0`: the (0,m,2)-nets, i.e. every leading principal minor S_k non-singular (eq. 3): row k
//!   restricted to its first k+1 entries must leave the span of the rows above (so exactly half of
//!   the 2^m rows qualify at each level, giving 2^(m(m−1)) matrices).
//! - `AnyT`: every invertible C2 (Table 2; a singular C2 repeats y values).
//! - `Restricted`: Sect. 3.2: C2 = [u; l C^(m−2) r; b] with the inner matrix fixed, t = 0.
//!
//! In `T0` only one net of each pair {C2, J·C2⁻¹·J} (the axis swap, which keeps d2 and t) is
//! searched, and each optimum found is reported with its image (see `SwapOrder`).

use super::conditions::{annihilator, Conditions};
use super::{push_digits, RowShard, ShardResult, ShardedSearch, StopToken};
use crate::isqrt;
use crate::f2::{cols_from_rows, rows, Basis};
use crate::{bail, check_m, mask, Result};

/// Which generator matrices are searched.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Space {
    T0,
    AnyT,
    /// The inner (m−2)×(m−2) matrix, by its rows (bit l = column l).
    Restricted { inner_rows: Vec<u32> },
}

/// The search for one m: which rows are allowed, and the bound.
#[derive(Clone, Debug)]
pub struct MatrixSearch {
    pub m: u32,
    pub space: Space,
    n: usize,
    /// `T0` only: search one net of each axis-swap pair (None: every C2).
    swap: Option<SwapOrder>,
}

impl MatrixSearch {
    pub fn new(m: u32, space: Space) -> Result<Self> {
        check_m(m)?;
        if m > 15 {
            bail!("the matrix search enumerates 2^m points per node: m ≤ 15, got {m}");
        }
        if let Space::Restricted { inner_rows } = &space {
            if m < 4 || inner_rows.len() != m as usize - 2 {
                bail!("the restricted search needs m ≥ 4 and an (m−2)×(m−2) inner matrix");
            }
        }
        let swap = (space == Space::T0).then(|| SwapOrder::new(m));
        Ok(MatrixSearch { m, space, n: 1 << m, swap })
    }

    /// The same search without the axis-swap reduction (every t = 0 C2 visited; for comparisons).
    pub fn without_swap_symmetry(mut self) -> Self {
        self.swap = None;
        self
    }

    /// The restricted search of Sect. 3.2 around C^(m−2) given by its columns.
    pub fn restricted(m: u32, inner_cols: &[u32]) -> Result<Self> {
        if m < 4 {
            bail!("the restricted search needs m ≥ 4, got {m}");
        }
        crate::f2::check_matrix(inner_cols, m - 2)?;
        Self::new(m, Space::Restricted { inner_rows: rows(inner_cols, m - 2) })
    }

    /// The rows allowed at depth k after `prefix` (= rows 0..k−1), in increasing order.
    pub fn candidates(&self, prefix: &[u32]) -> Vec<u32> {
        let m = self.m;
        let k = prefix.len();
        let all: Box<dyn Iterator<Item = u32>> = match &self.space {
            Space::Restricted { inner_rows } if k >= 1 && k + 1 < m as usize => {
                // Row k = (l_k, inner row k−1, r_k): two free bits, the first and the last column.
                let mid = inner_rows[k - 1] << 1;
                Box::new([0u32, 1].into_iter().flat_map(move |r| [0u32, 1].map(|l| mid | l | (r << (m - 1)))))
            }
            _ => Box::new(0..=mask(m)),
        };
        match &self.space {
            Space::AnyT => {
                let mut b = Basis::default();
                prefix.iter().for_each(|&r| {
                    b.insert(r);
                });
                all.filter(|&v| b.clone().insert(v)).collect()
            }
            Space::T0 | Space::Restricted { .. } => {
                // S_{k+1} non-singular: the first k+1 entries of the new row leave the span.
                let mk = mask(k as u32 + 1);
                let mut b = Basis::default();
                prefix.iter().for_each(|&r| {
                    b.insert(r & mk);
                });
                let mut v: Vec<u32> = all.filter(|&v| b.clone().insert(v & mk)).collect();
                v.sort_unstable();
                v
            }
        }
    }
}

impl ShardedSearch for MatrixSearch {
    /// C2 columns.
    type Optimum = Vec<u32>;

    fn children(&self, prefix: &[u32]) -> Vec<u32> {
        self.candidates(prefix)
    }

    fn max_depth(&self) -> usize {
        self.m as usize
    }

    /// Search the subtree below `prefix` for every C2 with d2 ≥ `floor` that attains the
    /// subtree's maximum.
    fn run_shard(&self, prefix: &[u32], floor: u64, stop: &StopToken) -> ShardResult<Vec<u32>> {
        let mut st = State {
            stop,
            s: self,
            y: vec![vec![0u16; self.n]; self.m as usize + 1],
            hits: vec![0u8; self.n],
            rows: Vec::with_capacity(self.m as usize),
            linv: vec![0; self.m as usize],
            u: vec![0; self.m as usize],
            swap_cut: false,
            singles: vec![Vec::new(); self.m as usize + 1],
            floor: floor.max(1),
            res: ShardResult::new(),
        };
        st.search_below(prefix);
        st.res
    }
}

struct State<'a> {
    s: &'a MatrixSearch,
    stop: &'a StopToken,
    /// y[k][i]: the top k bits of y(i) given rows 0..k−1 (u16: m ≤ 15, and SIMD-friendly).
    y: Vec<Vec<u16>>,
    /// Scratch: hits[i] = 1 when the pair (i, i+dx) is close enough in cells to matter.
    hits: Vec<u8>,
    rows: Vec<u32>,
    /// The factorisation C2 = L·U of the rows so far (see `SwapOrder`): linv[r] = row r of L⁻¹,
    /// u[r] = row r of U (bit c = column c).
    linv: Vec<u32>,
    u: Vec<u32>,
    /// The swap rule cuts the rows pushed last (see `SwapOrder`).
    swap_cut: bool,
    /// singles[k]: the pairs (i, j, combination 2·b_i + b_j) that cut a child of the node at
    /// depth k in one combination of their next digits only (see `child_conditions`).
    singles: Vec<Vec<(u32, u32, u8)>>,
    /// Prune below this: max(the floor given, the best found in this shard).
    floor: u64,
    res: ShardResult<Vec<u32>>,
}

/// The largest cell distance c at which a pair at x-distance dx can still cut, for cells of
/// height w: dx² + min(n/2, (c+1)·w − 1)² < floor. −1 if none; i64::MAX if every c cuts.
#[inline]
fn cut_threshold(dx2: u64, w: u64, half: u64, floor: u64) -> i64 {
    if dx2 >= floor {
        return -1;
    }
    let limit = isqrt(floor - dx2 - 1); // dy cuts iff dy ≤ limit
    if half <= limit {
        return i64::MAX;
    }
    ((limit + 1) / w) as i64 - 1
}

/// hits[i] = 1 iff the cells of y[i] and y[(i+dx) mod n] are at most t apart the shorter way
/// round (among `cells` cells). Written as two straight loops so that the compiler vectorises them.
#[inline]
fn cell_hits(y: &[u16], dx: usize, cells: u32, t: u32, hits: &mut [u8]) -> bool {
    let n = y.len();
    let (head, tail) = hits.split_at_mut(n - dx);
    let mut any = 0u8;
    let near = |p: u16, q: u16| -> u8 {
        let d = p.abs_diff(q) as u32;
        (d.min(cells - d) <= t) as u8
    };
    for ((h, &p), &q) in head.iter_mut().zip(&y[..n - dx]).zip(&y[dx..]) {
        *h = near(p, q);
        any |= *h;
    }
    for ((h, &p), &q) in tail.iter_mut().zip(&y[n - dx..]).zip(&y[..dx]) {
        *h = near(p, q);
        any |= *h;
    }
    any != 0
}

/// The indices i with hits[i] ≠ 0 (each 0 or 1), read as eight bytes at a time (hits are sparse).
#[inline]
fn hit_indices(hits: &[u8]) -> impl Iterator<Item = usize> + '_ {
    let words = hits.chunks_exact(8);
    let tail = words.remainder().iter().enumerate().filter(|(_, &h)| h != 0).map(|(b, _)| hits.len() / 8 * 8 + b);
    words
        .enumerate()
        .flat_map(|(k, c)| {
            let mut w = u64::from_le_bytes(c.try_into().expect("eight bytes"));
            std::iter::from_fn(move || {
                (w != 0).then(|| {
                    let b = w.trailing_zeros() / 8;
                    w &= !(0xffu64 << (8 * b));
                    8 * k + b as usize
                })
            })
        })
        .chain(tail)
}

impl RowShard for State<'_> {
    fn push_row(&mut self, k: usize, r: u32) {
        self.rows.truncate(k);
        self.rows.push(r);
        if let Some(sw) = &self.s.swap {
            lu_row(k, r, &mut self.linv, &mut self.u);
            // A prefix cut by the swap rule stays cut at every depth below (its first differing
            // key entry does not change), so its digits are never read: skip them.
            self.swap_cut = sw.prunes(k + 1, &self.linv, &self.u);
            if self.swap_cut {
                return;
            }
        }
        push_digits(&mut self.y, k, r);
    }

    fn bound_prunes(&mut self, k: usize) -> bool {
        self.bound_prunes(k)
    }

    fn descend(&mut self, k: usize) {
        self.descend(k)
    }

    fn result(&mut self) -> &mut ShardResult<Vec<u32>> {
        &mut self.res
    }
}

impl State<'_> {
    /// Whether some pair's largest possible toroidal distance, given the top k bits of every y,
    /// is below the floor.
    fn bound_prunes(&mut self, k: usize) -> bool {
        if self.swap_cut {
            return true;
        }
        let m = self.s.m;
        let n = self.s.n;
        let w = 1u64 << (m - k as u32);
        let cells = 1u32 << k;
        let half = n as u64 / 2;
        for dx in 1..=half {
            if dx * dx >= self.floor {
                break;
            }
            let cmax = cut_threshold(dx * dx, w, half, self.floor);
            if cmax < 0 {
                continue;
            }
            let t = cmax.min(cells as i64) as u32;
            if cell_hits(&self.y[k], dx as usize, cells, t, &mut self.hits) {
                return true;
            }
        }
        false
    }

    /// Exact toroidal d2 of a complete C2 (all pairs with dx² below the best so far).
    fn exact_d2(&self) -> u64 {
        let n = self.s.n;
        let y = &self.y[self.s.m as usize];
        let half = n as u64 / 2;
        let nmask = n - 1;
        let mut best = u64::MAX;
        for dx in 1..=half {
            if dx * dx >= best {
                break;
            }
            for i in 0..n {
                let j = (i + dx as usize) & nmask;
                let d = (y[i] as i64 - y[j] as i64).unsigned_abs();
                let d = d.min(n as u64 - d);
                best = best.min(dx * dx + d * d);
            }
        }
        best
    }

    /// Linear conditions on the next row v that every child must meet to survive the bound.
    ///
    /// For a pair (i, j) the next digits are b_i = parity(v & i), b_j = parity(v & j). Which of the
    /// four (b_i, b_j) would make the pair cut the child is known from the current cells; when the
    /// surviving combinations are an affine set (b_i = b_j, b_i ≠ b_j, b_i fixed, b_j fixed or one
    /// combination), they give one or two equations v·z = r. Children violating an equation are cut
    /// without their own O(n) bound check. Every pair that can cut a child is visited here (a
    /// child's cells are at least 2·c − 1 apart when the parent's are c apart), so the pairs with
    /// one cutting combination, kept in `singles[k]`, are all the bound needs besides the
    /// equations: a child meeting the equations is cut by the bound iff one of them matches it.
    fn child_conditions(&mut self, k: usize) -> Option<Conditions> {
        let m = self.s.m;
        let n = self.s.n;
        let y = &self.y[k];
        let w = 1u64 << (m - k as u32 - 1);
        let cells = 2u64 << k;
        let half = n as u64 / 2;
        let floor = self.floor;
        let nmask = n - 1;
        let mut cond = Conditions::default();
        self.singles[k].clear();
        let parent_cells = 1u32 << k;
        let mut hits = std::mem::take(&mut self.hits);
        let mut alive = true;
        'dx: for dx in 1..=half {
            let dx2 = dx * dx;
            if dx2 >= floor {
                break;
            }
            let cmax = cut_threshold(dx2, w, half, floor);
            if cmax < 0 {
                continue;
            }
            // Children's cells are at least 2·c_parent − 1 apart: only pairs with
            // c_parent ≤ (cmax + 1) / 2 can cut a child.
            let t = ((cmax.min(2 * parent_cells as i64) + 1) / 2) as u32;
            if !cell_hits(y, dx as usize, parent_cells, t, &mut hits) {
                continue;
            }
            for i in hit_indices(&hits) {
                let j = (i + dx as usize) & nmask;
                let (yi, yj) = (2 * y[i] as i64, 2 * y[j] as i64);
                // Bit (2·bi + bj) of `cut` is set when that combination makes the pair cut the child.
                let mut cut = 0u8;
                for combo in 0..4u8 {
                    let d = ((yi + (combo >> 1) as i64) - (yj + (combo & 1) as i64)).unsigned_abs();
                    let c = d.min(cells - d);
                    let dy = ((c + 1) * w - 1).min(half);
                    if dx2 + dy * dy < floor {
                        cut |= 1 << combo;
                    }
                }
                if cut.count_ones() == 1 {
                    self.singles[k].push((i as u32, j as u32, cut.trailing_zeros() as u8));
                } else if !cond.add_pair(cut, i as u32, j as u32) {
                    alive = false;
                    break 'dx;
                }
            }
        }
        self.hits = hits;
        alive.then_some(cond)
    }

    fn descend(&mut self, k: usize) {
        if self.stop.is_stopped() {
            self.res.complete = false;
            return;
        }
        self.res.stats.nodes += 1;
        self.res.stats.by_depth[k] += 1;
        let m = self.s.m as usize;
        if k == m {
            self.res.stats.leaves += 1;
            let d2 = self.exact_d2();
            if d2 >= self.floor {
                let c2 = cols_from_rows(&self.rows, self.s.m);
                if self.s.swap.is_some() {
                    // The image under the axis swap was not searched (or is C2 itself).
                    let image = swap_axes(&c2, self.s.m).expect("t = 0 matrices are invertible");
                    if image != c2 {
                        self.res.offer(d2, || image);
                    }
                }
                self.res.offer(d2, || c2);
                self.floor = d2;
            }
            return;
        }
        // The pair conditions first: they usually show that no child survives, and cost less than
        // listing the candidate rows.
        let Some(mut cond) = self.child_conditions(k) else {
            self.res.stats.pruned += 1;
            return;
        };
        if self.s.space == Space::T0 {
            // t = 0 is one more equation on the next row (eq. 3: v·z = 1, z vanishing on the rows
            // above cut to columns 0..k): solve for the children instead of filtering the 2^(m−1)
            // candidates; the others count as pruned, as when filtered.
            let mk = mask(k as u32 + 1);
            let above: Vec<u32> = self.rows[..k].iter().map(|&r| r & mk).collect();
            let z = annihilator(&above, k as u32 + 1).expect("a valid t = 0 prefix");
            let children = if cond.add(z, 1) { cond.solutions(self.s.m) } else { Vec::new() };
            self.res.stats.pruned += (1u64 << (self.s.m - 1)) - children.len() as u64;
            self.expand_t0(k, children);
            return;
        }
        let candidates = self.s.candidates(&self.rows[..k]);
        self.expand(k, candidates, |r| cond.holds(r));
    }
}

impl State<'_> {
    /// The children of a `T0` node at depth k, which meet the equations of `child_conditions(k)`:
    /// the bound of each is the list of one-combination pairs (as exact as `bound_prunes`, at the
    /// floor the list was made with; if the floor rose since, the full check runs as well).
    fn expand_t0(&mut self, k: usize, children: Vec<u32>) {
        let floor = self.floor;
        let singles = std::mem::take(&mut self.singles[k]);
        let parity = |v: u32, i: u32| (v & i).count_ones() & 1;
        for r in children {
            if singles.iter().any(|&(i, j, combo)| 2 * parity(r, i) + parity(r, j) == combo as u32) {
                self.res.stats.pruned += 1;
                continue;
            }
            self.push_row(k, r);
            if self.swap_cut || (self.floor != floor && self.bound_prunes(k + 1)) {
                self.res.stats.pruned += 1;
                continue;
            }
            self.descend(k + 1);
            if !self.res.complete {
                break;
            }
        }
        self.singles[k] = singles;
    }
}

/// Which net of an axis-swap pair the `T0` search keeps, decided as early as the rows allow.
///
/// A t = 0 C2 has non-singular leading principal minors, so C2 = L·U with L lower and U upper
/// unitriangular, uniquely. Then J·C2⁻¹·J = (J·U⁻¹·J)·(J·L⁻¹·J) is again such a product, so with
/// B = L and A = J·U⁻¹·J (both lower unitriangular) the swap exchanges A and B. Keep C2 iff
/// key(B) ≤ key(A) lexicographically, key(X) = the entries of X⁻¹ below the diagonal in a fixed
/// order: of C2 and its image (distinct iff A ≠ B) exactly one is kept, a symmetric one once.
/// After rows 0..k−1 the search knows L's top k rows, hence rows 0..k−1 of B⁻¹ = L⁻¹, and U's top
/// k rows, hence rows m−k..m−1 of A⁻¹ = J·U·J; entry (r, c) of both is known once
/// k ≥ max(r + 1, m − r), so the key lists entries in that order and a prefix whose known part
/// already compares greater is cut. (Before depth ⌊m/2⌋ + 1 nothing is known of both: there the
/// known parts of the two nets are independent, and no rule on prefixes can prune.)
#[derive(Clone, Debug)]
struct SwapOrder {
    m: usize,
    /// (r, c) of X⁻¹, in key order.
    entries: Vec<(u8, u8)>,
    /// known[k] = how many leading entries are known after k rows.
    known: Vec<usize>,
}

impl SwapOrder {
    fn new(m: u32) -> Self {
        let m = m as usize;
        let when = |r: usize| (r + 1).max(m - r);
        let mut entries: Vec<(u8, u8)> = (1..m).flat_map(|r| (0..r).map(move |c| (r as u8, c as u8))).collect();
        entries.sort_by_key(|&(r, c)| (when(r as usize), r, c));
        let known = (0..=m).map(|k| entries.iter().filter(|&&(r, _)| when(r as usize) <= k).count()).collect();
        SwapOrder { m, entries, known }
    }

    /// After rows 0..k−1 (linv, u as in the search's state): whether every completion has
    /// key(B) > key(A), i.e. whether its image under the swap is the one searched.
    #[inline]
    fn prunes(&self, k: usize, linv: &[u32], u: &[u32]) -> bool {
        let m = self.m;
        for &(r, c) in &self.entries[..self.known[k]] {
            let (r, c) = (r as usize, c as usize);
            let b = linv[r] >> c & 1;
            let a = u[m - 1 - r] >> (m - 1 - c) & 1;
            if a != b {
                return b > a;
            }
        }
        false
    }
}

/// Row k of the factorisation C2 = L·U (t = 0) from row k of C2 and the rows above: row k of U is
/// row k of C2 plus the rows of U that clear its columns 0..k−1 (the pivot of U's row c is column
/// c), and row k of L⁻¹ records which rows were added.
#[inline]
fn lu_row(k: usize, row: u32, linv: &mut [u32], u: &mut [u32]) {
    let (mut v, mut comb) = (row, 1u32 << k);
    for c in 0..k {
        if v >> c & 1 == 1 {
            v ^= u[c];
            comb ^= linv[c];
        }
    }
    u[k] = v;
    linv[k] = comb;
}

/// The map C2 → J·C2⁻¹·J: swapping the two axes of the net (C2, J) and renumbering its points
/// (C1·D, C2·D with D = C2⁻¹·J generate the same set). It keeps t and every toroidal distance.
pub fn swap_axes(c2: &[u32], m: u32) -> Result<Vec<u32>> {
    let j = crate::f2::anti_identity(m);
    let inv = crate::f2::inverse(c2, m)?;
    Ok(crate::f2::mul(&crate::f2::mul(&j, &inv, m), &j, m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::printed;
    use crate::distance::min_distance2;
    use crate::f2::{anti_identity, is_invertible};
    use crate::net::DigitalNet;
    use crate::quality::{digital_t, is_t0_s2};
    use crate::search::testing::{all_best, solve};
    use crate::search::merge;

    fn d2_of(c2: &[u32], m: u32) -> u64 {
        let net = DigitalNet::new(m, vec![anti_identity(m), c2.to_vec()]).unwrap();
        min_distance2(&net.points(), 2, m, true).unwrap().d2
    }

    /// Plain enumeration of every m×m matrix, no pruning, no candidate generator.
    fn plain(m: u32, keep: impl Fn(&[u32]) -> bool) -> (u64, Vec<Vec<u32>>) {
        let cols = |bits: u64| -> Vec<u32> { (0..m).map(|l| ((bits >> (l * m)) as u32) & mask(m)).collect() };
        all_best((0u64..(1u64 << (m * m))).map(cols).filter(|c| keep(c)).map(|c| (d2_of(&c, m), c)))
    }

    fn search(s: &MatrixSearch, depth: usize, floor: u64) -> (u64, Vec<Vec<u32>>) {
        let (best, opt) = solve(s, depth, floor);
        (best.unwrap_or(0), opt)
    }

    #[test]
    fn t0_branch_and_bound_equals_plain_enumeration() {
        for m in 1..=4 {
            let s = MatrixSearch::new(m, Space::T0).unwrap();
            let want = plain(m, |c| is_t0_s2(c, m));
            for depth in [0, 1, 2] {
                assert_eq!(search(&s, depth, 1), want, "m = {m}, depth {depth}");
            }
            // A floor at the optimum keeps every optimum; above it nothing is found.
            assert_eq!(search(&s, 1, want.0), want);
            assert_eq!(search(&s, 1, want.0 + 1).1.len(), 0);
        }
    }

    #[test]
    fn any_t_branch_and_bound_equals_plain_enumeration() {
        for m in 1..=4 {
            let s = MatrixSearch::new(m, Space::AnyT).unwrap();
            let want = plain(m, |c| is_invertible(c, m));
            assert_eq!(search(&s, 1, 1), want, "m = {m}");
        }
    }

    #[test]
    fn t0_count_is_2_to_m_m_minus_1() {
        for m in 1..=4u32 {
            let s = MatrixSearch::new(m, Space::T0).unwrap();
            assert_eq!(s.shards(m as usize).len() as u64, 1u64 << (m * (m - 1)));
        }
    }

    #[test]
    fn paper_maxima_m2_to_m5_and_the_printed_optima() {
        let want = [(2, 2), (3, 8), (4, 13), (5, 29)];
        for (m, d2) in want {
            let s = MatrixSearch::new(m, Space::T0).unwrap();
            let (best, opt) = search(&s, 2, 1);
            assert_eq!(best, d2);
            for &(name, pm, _, _) in crate::construct::PRINTED {
                if pm == m && name.starts_with("fig") {
                    assert!(opt.contains(&printed(name).unwrap().1), "{name} among the optima");
                }
            }
            // The optima are closed under the axis swap (a proven symmetry).
            for c in &opt {
                assert!(opt.contains(&swap_axes(c, m).unwrap()));
                assert_eq!(digital_t(&DigitalNet::new(m, vec![anti_identity(m), c.clone()]).unwrap()), 0);
            }
        }
    }

    #[test]
    fn swap_axes_keeps_d2_and_t() {
        for &(name, m, _, d2) in crate::construct::PRINTED {
            let c = printed(name).unwrap().1;
            let sw = swap_axes(&c, m).unwrap();
            assert_eq!(d2_of(&sw, m), d2, "{name}");
            assert!(is_t0_s2(&sw, m));
            assert_eq!(swap_axes(&sw, m).unwrap(), c);
        }
    }

    /// The L·U factors of a t = 0 C2 (columns) by `lu_row`, as the search builds them.
    fn factors(c2: &[u32], m: u32) -> (Vec<u32>, Vec<u32>) {
        let (mut linv, mut u) = (vec![0; m as usize], vec![0; m as usize]);
        for (k, &r) in rows(c2, m).iter().enumerate() {
            lu_row(k, r, &mut linv, &mut u);
        }
        (linv, u)
    }

    /// The depths at which the swap rule cuts C2's prefix (empty: C2 is the net searched).
    fn swap_cuts(c2: &[u32], m: u32) -> Vec<usize> {
        let (linv, u) = factors(c2, m);
        let sw = SwapOrder::new(m);
        (0..=m as usize).filter(|&k| sw.prunes(k, &linv, &u)).collect()
    }

    proptest::proptest! {
        /// The axis swap on random t = 0 matrices: d2 by the brute-force kernel and t by
        /// counting every elementary interval are unchanged, and it is an involution.
        #[test]
        fn swap_axes_keeps_d2_and_t_of_random_t0_nets(m in 1u32..=8, seed in proptest::prelude::any::<u64>()) {
            let mut rng = crate::bits::SplitMix64(seed);
            let c2 = crate::search::conditions::random_t0(m, 2, |n| rng.below(n)).remove(0);
            let sw = swap_axes(&c2, m).unwrap();
            let pts = |c: &[u32]| DigitalNet::new(m, vec![anti_identity(m), c.to_vec()]).unwrap().points();
            let (p, q) = (pts(&c2), pts(&sw));
            proptest::prop_assert_eq!(crate::distance::min_distance2_brute(&p, 2, m, true).d2,
                                      crate::distance::min_distance2_brute(&q, 2, m, true).d2);
            proptest::prop_assert_eq!(crate::quality::point_set_t(&q, 2, m).unwrap(), 0);
            proptest::prop_assert_eq!(crate::quality::point_set_t(&p, 2, m).unwrap(), 0);
            proptest::prop_assert_eq!(swap_axes(&sw, m).unwrap(), c2);
        }

        /// The swap rule keeps exactly one net of each pair (both when they are one), and a
        /// prefix it cuts is cut again at every later depth (so a cut never loses a kept net).
        #[test]
        fn swap_rule_keeps_one_of_each_pair(m in 1u32..=10, seed in proptest::prelude::any::<u64>()) {
            let mut rng = crate::bits::SplitMix64(seed);
            let c2 = crate::search::conditions::random_t0(m, 2, |n| rng.below(n)).remove(0);
            let sw = swap_axes(&c2, m).unwrap();
            let (a, b) = (swap_cuts(&c2, m), swap_cuts(&sw, m));
            if sw == c2 {
                proptest::prop_assert!(a.is_empty());
            } else {
                proptest::prop_assert!(a.is_empty() != b.is_empty(), "{:?} {:?}", a, b);
            }
            for cuts in [a, b] {
                if let Some(&first) = cuts.first() {
                    proptest::prop_assert_eq!(cuts, (first..=m as usize).collect::<Vec<_>>());
                    proptest::prop_assert!(first > m as usize / 2, "no rule can cut before depth m/2 + 1");
                }
            }
        }
    }

    /// The factors are those of C2: L⁻¹·C2 = U, L⁻¹ lower and U upper unitriangular.
    #[test]
    fn lu_rows_factor_c2() {
        let mut rng = crate::bits::SplitMix64(3);
        for m in 1..=10u32 {
            for _ in 0..50 {
                let c2 = crate::search::conditions::random_t0(m, 2, |n| rng.below(n)).remove(0);
                let (linv, u) = factors(&c2, m);
                let r = rows(&c2, m);
                for k in 0..m as usize {
                    let combo = (0..m as usize).filter(|&c| linv[k] >> c & 1 == 1).fold(0, |acc, c| acc ^ r[c]);
                    assert_eq!(combo, u[k]);
                    assert_eq!(linv[k] & !mask(k as u32 + 1), 0);
                    assert_eq!(linv[k] >> k & 1, 1);
                    assert_eq!(u[k] & mask(k as u32 + 1), 1 << k);
                }
            }
        }
    }

    /// With and without the swap reduction: the same maximum and the same optima, fewer nodes.
    #[test]
    fn swap_reduced_search_lists_every_optimum() {
        for m in 2..=6 {
            let full = MatrixSearch::new(m, Space::T0).unwrap().without_swap_symmetry();
            let half = MatrixSearch::new(m, Space::T0).unwrap();
            for floor in [1, 0] {
                let floor = if floor == 0 { search(&full, 2, 1).0 } else { floor };
                assert_eq!(search(&half, 2, floor), search(&full, 2, floor), "m = {m}, floor {floor}");
            }
            // The optimum as the floor: both searches stop at it, and the reduced one visits fewer nodes.
            let opt = search(&full, 2, 1).0;
            let nodes = |s: &MatrixSearch| merge(&s.run_shards(&s.shards(2), opt, &StopToken::new())).stats.nodes;
            let (f, h) = (nodes(&full), nodes(&half));
            assert!(h <= f && (m < 5 || h < f), "m = {m}: {h} nodes against {f}");
        }
    }

    #[test]
    fn restricted_space_reproduces_fig12_m7() {
        let inner = printed("eq5-m5").unwrap().1;
        let s = MatrixSearch::restricted(7, &inner).unwrap();
        let (best, opt) = search(&s, 1, 1);
        assert_eq!(best, 98);
        assert!(opt.contains(&printed("fig12-m7").unwrap().1));
    }

    #[test]
    fn hit_indices_are_the_nonzero_bytes() {
        let mut rng = crate::bits::SplitMix64(5);
        for len in [1usize, 2, 4, 7, 8, 9, 16, 64, 100, 256] {
            for _ in 0..20 {
                let hits: Vec<u8> = (0..len).map(|_| (rng.below(5) == 0) as u8).collect();
                let want: Vec<usize> = (0..len).filter(|&i| hits[i] != 0).collect();
                assert_eq!(hit_indices(&hits).collect::<Vec<_>>(), want);
            }
        }
    }

    #[test]
    fn shards_and_prefix_validation() {
        let s = MatrixSearch::new(4, Space::T0).unwrap();
        for p in s.shards(2) {
            assert!(s.is_valid_prefix(&p));
        }
        assert!(!s.is_valid_prefix(&[0]));
    }

    #[test]
    fn stop_token_marks_shards_incomplete() {
        let s = MatrixSearch::new(5, Space::T0).unwrap();
        let stop = StopToken::new();
        assert!(s.run_shard(&[], 1, &stop).complete);
        stop.stop();
        assert!(!s.run_shard(&[], 1, &stop).complete);
    }
}
