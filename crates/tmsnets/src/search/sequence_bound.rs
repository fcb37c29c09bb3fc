//! Upper bounds for progressive (0,2)-sequences: no sequence of 2^m points has r_k ≥ r for every
//! prefix k = 1..m, proved by branch and bound.
//!
//! Why the flips of one tree are enough: in Sobol's labelling every (0,2)-sequence is an Owen
//! scramble of Sobol' (`forced_pairings` checks the one step of that induction which is not
//! immediate). So a sequence is a choice of one flip per node of the x and y digit trees, and the
//! prefix 2^k is the label range [0, 2^k).
//!
//! The tree: flips are fixed node by node; a point whose first d digits of a coordinate are known
//! lies in an interval of width 2^-d. Two points can be no farther apart than the farthest points
//! of their cells, so a pair whose cells are too close for the target of their smallest common
//! prefix cuts the branch. The test is exact: integers throughout, the target a decimal fraction.
//! Digits below the cell resolution stay free, so a leaf is a configuration the relaxation cannot
//! refute, not yet a sequence that reaches the target (`realize` places it at the cell centres).

use super::{ShardResult, ShardedSearch, StopToken};
use crate::{bail, Result};

/// The value a shard reports for a leaf. Once the driver knows one it passes it back as the floor,
/// and later shards return at once: the answer is already "not proved".
pub const LEAF: u64 = 2;

/// The largest sequence length (2^m points) and cell depth the exact test is sized for.
pub const MAX_M: u32 = 10;
pub const MAX_CELLS: u32 = 14;
/// The deepest level `forced_pairings` checks: sequences of up to 2^20 points, as shipped.
pub const MAX_LEVEL: u32 = 20;

/// Sobol's second coordinate: digit r of label j is the parity of the bits c of j with binom(c, r)
/// odd, i.e. r ⊆ c (Lucas). Digit r is stored in bit r.
pub fn sobol_y_digits(j: u32, m: u32) -> u32 {
    let mut y = 0;
    for r in 0..m {
        let mut parity = 0;
        for c in 0..m {
            if (c & r) == r && (j >> c) & 1 == 1 {
                parity ^= 1;
            }
        }
        y |= parity << r;
    }
    y
}

/// A node of the x (axis 0) or y (axis 1) digit tree: the flip of digit `depth` of every label
/// whose unscrambled digits 0..depth equal `prefix`.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Node {
    axis: usize,
    depth: u32,
    prefix: u32,
    members: Vec<u32>,
}

/// The branch and bound for one (m, target, cell depth).
pub struct SequenceBound {
    m: u32,
    cells: u32,
    /// Target r = num / den.
    num: u64,
    den: u64,
    /// Unscrambled digits of every label (bit d = digit d): x is the radical inverse, y Sobol's.
    digits: [Vec<u32>; 2],
    nodes: Vec<Node>,
}

/// A target r as num / den.
type Fraction = (u64, u64);

/// What the bound and the SAT encoding (`what`, for the error) both check and need: m and the cell
/// depth in range, the target parsed, and the unscrambled digits of every label (x the radical
/// inverse, y Sobol's).
pub(super) fn question(m: u32, target: &str, cells: u32, what: &str) -> Result<(Fraction, [Vec<u32>; 2])> {
    if !(2..=MAX_M).contains(&m) {
        bail!("m must be in 2..={MAX_M} for {what}, got {m}");
    }
    if !(m..=MAX_CELLS).contains(&cells) {
        bail!("the cell depth must be in m..={MAX_CELLS} (cells of side 2^-depth), got {cells}");
    }
    let target = parse_target(target)?;
    let n = 1u32 << m;
    Ok((target, [(0..n).collect(), (0..n).map(|j| sobol_y_digits(j, m)).collect()]))
}

/// Parse a decimal fraction such as "0.5" or "0.6125" exactly (at most 6 decimals).
pub fn parse_target(s: &str) -> Result<(u64, u64)> {
    let t = s.trim();
    let (int, frac) = t.split_once('.').unwrap_or((t, ""));
    if int.is_empty() && frac.is_empty() || !int.chars().chain(frac.chars()).all(|c| c.is_ascii_digit()) || frac.len() > 6 {
        bail!("the target r must be a decimal fraction with at most 6 decimals, such as 0.5; got '{s}'");
    }
    let den = 10u64.pow(frac.len() as u32);
    let num = int.parse::<u64>().unwrap_or(0) * den + frac.parse::<u64>().unwrap_or(0);
    if num == 0 || num > den {
        bail!("the target r must be in (0, 1]; got '{s}'");
    }
    Ok((num, den))
}

impl SequenceBound {
    pub fn new(m: u32, target: &str, cells: u32) -> Result<Self> {
        let ((num, den), digits) = question(m, target, cells, "the sequence bound")?;
        let n = 1u32 << m;
        // Every node down to the cell depth; below depth m each label has its own node.
        let mut nodes = Vec::new();
        for depth in 0..cells {
            for (axis, dig) in digits.iter().enumerate() {
                let mask = (1u32 << depth) - 1; // depth < cells ≤ MAX_CELLS
                let mut by_prefix = std::collections::BTreeMap::<u32, Vec<u32>>::new();
                for j in 0..n {
                    by_prefix.entry(dig[j as usize] & mask).or_default().push(j);
                }
                nodes.extend(by_prefix.into_iter().map(|(prefix, members)| Node { axis, depth, prefix, members }));
            }
        }
        // Order: a node is needed to resolve prefix 2^k to k + 3 digits once its first label is in
        // that prefix; within that, coarse digits first. Resolving each prefix before touching the
        // next one's fine digits makes the cuts come early (measured: 7x fewer nodes than depth order).
        nodes.sort_by_key(|v| {
            let first = v.members[0];
            let level = 32 - first.leading_zeros();
            (level.max((v.depth + 1).saturating_sub(4)), v.depth, first, v.axis)
        });
        // `apply` appends digits in order: every node's parent (same axis, one digit shorter) comes first.
        debug_assert!(nodes.iter().enumerate().all(|(i, v)| v.depth == 0
            || nodes[..i].iter().any(|u| u.axis == v.axis && u.depth + 1 == v.depth && v.members.iter().all(|j| u.members.contains(j)))));
        Ok(SequenceBound { m, cells, num, den, digits, nodes })
    }

    pub fn m(&self) -> u32 {
        self.m
    }

    /// Number of nodes (the depth of the tree).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The torus translation by 1/2 (x ^ 2^31, toggles the depth-0 flip) and the digit complement
    /// x -> 2^32 - 1 - x (toggles every flip) keep every distance and every label, so the depth-0
    /// flip and the depth-1 flip of prefix 0 may be taken as 0 on each axis.
    fn fixed(&self, v: usize) -> bool {
        let n = &self.nodes[v];
        n.depth == 0 || (n.depth == 1 && n.prefix == 0)
    }

    /// The points at the centres of their cells, as 32-bit coordinates (label order).
    pub fn realize(&self, flips: &[u32]) -> Result<Vec<[u32; 2]>> {
        if flips.len() != self.nodes.len() {
            bail!("expected {} flips, got {}", self.nodes.len(), flips.len());
        }
        let mut st = State::new(self);
        for (v, &f) in flips.iter().enumerate() {
            st.apply(v, f & 1);
        }
        let b = self.cells;
        Ok((0..1usize << self.m)
            .map(|i| {
                let c = |a: usize| ((st.value[i][a] as u32) << (32 - b)) | (1u32 << (31 - b));
                [c(0), c(1)]
            })
            .collect())
    }
}

/// What is known of every point during the search: the first `known` digits of each coordinate.
struct State<'a> {
    s: &'a SequenceBound,
    known: Vec<[u32; 2]>,
    value: Vec<[u64; 2]>,
}

/// The largest toroidal distance between a point of [a, a + wa) and one of [b, b + wb) on a
/// circle of circumference g (a supremum: the endpoints count).
fn farthest(a: u64, wa: u64, b: u64, wb: u64, g: u64) -> u64 {
    let half = g / 2;
    if wa + wb >= g {
        return half;
    }
    // Differences b' - a' fill the interval (b - a - wa, b - a + wb) modulo g.
    let lo = (b + g - a % g + g - wa) % g;
    let hi = lo + wa + wb;
    if (lo <= half && half <= hi) || hi >= g + half {
        return half;
    }
    let circ = |t: u64| {
        let t = t % g;
        t.min(g - t)
    };
    circ(lo).max(circ(hi))
}

impl<'a> State<'a> {
    fn new(s: &'a SequenceBound) -> Self {
        let n = 1usize << s.m;
        State { s, known: vec![[0, 0]; n], value: vec![[0, 0]; n] }
    }

    fn apply(&mut self, v: usize, flip: u32) {
        let node = &self.s.nodes[v];
        for &j in &node.members {
            let j = j as usize;
            let digit = ((self.s.digits[node.axis][j] >> node.depth) & 1 ^ flip) as u64;
            self.value[j][node.axis] = self.value[j][node.axis] * 2 + digit;
            self.known[j][node.axis] += 1;
        }
    }

    fn undo(&mut self, v: usize) {
        let node = &self.s.nodes[v];
        for &j in &node.members {
            self.value[j as usize][node.axis] >>= 1;
            self.known[j as usize][node.axis] -= 1;
        }
    }

    /// Whether points i and j can still be far enough apart for the prefix 2^k0 that first holds
    /// both: r_k0 = d2 · 2^k0 · √3/2 ≥ num/den, i.e. 3 (s 2^k0 den)^2 ≥ (2 num G^2)^2 with d2 = s/G^2.
    fn pair_ok(&self, i: usize, j: usize) -> bool {
        let c = self.s.cells;
        let g = 1u64 << c;
        let mut s = 0u64;
        for a in 0..2 {
            let wa = 1u64 << (c - self.known[i][a]);
            let wb = 1u64 << (c - self.known[j][a]);
            let u = farthest(self.value[i][a] * wa, wa, self.value[j][a] * wb, wb, g);
            s += u * u;
        }
        let k0 = 32 - (i.max(j) as u32).leading_zeros();
        let lhs = (s as u128) << k0;
        let lhs = lhs * self.s.den as u128;
        let rhs = 2 * self.s.num as u128 * (g as u128 * g as u128);
        3 * lhs * lhs >= rhs * rhs
    }

    /// Whether every pair touching the members of node v still passes.
    fn members_ok(&self, v: usize) -> bool {
        let n = self.known.len();
        self.s.nodes[v].members.iter().all(|&i| (0..n).all(|j| j == i as usize || self.pair_ok(i as usize, j)))
    }
}

struct Dfs<'a, 'b> {
    st: State<'a>,
    flips: Vec<u32>,
    out: ShardResult<Vec<u32>>,
    stop: &'b StopToken,
}

impl Dfs<'_, '_> {
    /// Depth first to the first leaf; true once found (or stopped).
    fn go(&mut self, v: usize) -> bool {
        self.out.stats.nodes += 1;
        if self.out.stats.nodes.is_multiple_of(4096) && self.stop.is_stopped() {
            self.out.complete = false;
            return true;
        }
        if v == self.st.s.nodes.len() {
            self.out.stats.leaves += 1;
            self.out.offer(LEAF, || self.flips.clone());
            return true;
        }
        for f in 0..if self.st.s.fixed(v) { 1 } else { 2 } {
            self.st.apply(v, f);
            self.flips.push(f);
            let ok = self.st.members_ok(v);
            let done = if ok { self.go(v + 1) } else {
                self.out.stats.pruned += 1;
                false
            };
            self.flips.pop();
            self.st.undo(v);
            if done {
                return true;
            }
        }
        false
    }
}

impl ShardedSearch for SequenceBound {
    /// The flips of a leaf (one per node, in the search's order).
    type Optimum = Vec<u32>;

    fn children(&self, prefix: &[u32]) -> Vec<u32> {
        let v = prefix.len();
        if v >= self.nodes.len() {
            return vec![];
        }
        let mut st = State::new(self);
        for (w, &f) in prefix.iter().enumerate() {
            st.apply(w, f);
            if f > 1 || (f == 1 && self.fixed(w)) || !st.members_ok(w) {
                return vec![];
            }
        }
        (0..if self.fixed(v) { 1 } else { 2 })
            .filter(|&f| {
                st.apply(v, f);
                let ok = st.members_ok(v);
                st.undo(v);
                ok
            })
            .collect()
    }

    fn max_depth(&self) -> usize {
        self.nodes.len()
    }

    /// The first leaf below `prefix` (best = LEAF, the flips as the optimum), or none: then no
    /// sequence below it reaches the target. With floor ≥ LEAF a leaf is known and nothing is run.
    fn run_shard(&self, prefix: &[u32], floor: u64, stop: &StopToken) -> ShardResult<Vec<u32>> {
        if floor >= LEAF {
            return ShardResult::new();
        }
        let mut dfs = Dfs { st: State::new(self), flips: prefix.to_vec(), out: ShardResult::new(), stop };
        for (w, &f) in prefix.iter().enumerate() {
            dfs.st.apply(w, f);
        }
        dfs.go(prefix.len());
        dfs.out
    }
}

/// Every permutation rho of the labels [0, 2^(l-1)) of Sobol's first 2^(l-1) points such that
/// the new point x-paired with label p (sharing l-1 leading x digits) and y-paired with rho(p)
/// makes the 2^l points a (0,l,2)-net (counted box by box: for each s in 1..l, the new points of
/// an x-cell of depth s must fill exactly the y-cells of depth l-s its old points miss). If
/// rho(p) = p ^ w_l is the only one, the level-l points of every (0,2)-sequence extend its
/// Owen-scrambled-Sobol' structure: by induction every (0,2)-sequence of up to 2^l points is an
/// Owen scramble of Sobol' in Sobol's labelling. Returns every solution (at most `limit`).
pub fn forced_pairings(l: u32, limit: usize) -> Result<Vec<Vec<u32>>> {
    pairings(l, limit, false)
}

/// `forced_pairings`, with the candidates y-partners for each p found either by walking the y
/// digits (each depth is one of the conditions, so about one path survives: O(n l) per p) or, with
/// `scan`, by testing every q (O(n^2), the obviously-correct version the tests compare against).
pub fn pairings(l: u32, limit: usize, scan: bool) -> Result<Vec<Vec<u32>>> {
    if !(2..=MAX_LEVEL).contains(&l) {
        bail!("the level must be in 2..={MAX_LEVEL}, got {l}");
    }
    let n = 1usize << (l - 1);
    let y: Vec<u32> = (0..n as u32).map(|j| sobol_y_digits(j, l - 1)).collect();
    // The old points form a (0,l-1,2)-net: their l-1 leading y digits tell them apart.
    let mut owner = vec![u32::MAX; n];
    for (q, &v) in y.iter().enumerate() {
        debug_assert_eq!(owner[v as usize], u32::MAX);
        owner[v as usize] = q as u32;
    }
    // For x-cell depth s (labels ≡ c mod 2^s) the y-cells of depth l - s: owned by its old points
    // (bit set in `own`) or already hit by a new point (`hit`); index [s][c][y-cell].
    let cell = |q: usize, s: u32| (y[q] & ((1u32 << (l - s)) - 1)) as usize;
    let mut own: Vec<Vec<Vec<bool>>> = vec![vec![]; l as usize];
    for s in 1..l {
        own[s as usize] = vec![vec![false; 1 << (l - s)]; 1 << s];
        for p in 0..n {
            own[s as usize][p & ((1 << s) - 1)][cell(p, s)] = true;
        }
    }
    let mut hit = own.clone();
    for row in hit.iter_mut().flatten() {
        row.iter_mut().for_each(|b| *b = false);
    }
    struct Ctx<'a> {
        l: u32,
        n: usize,
        scan: bool,
        own: &'a [Vec<Vec<bool>>],
        owner: &'a [u32],
        hit: Vec<Vec<Vec<bool>>>,
        used: Vec<bool>,
        rho: Vec<u32>,
        out: Vec<Vec<u32>>,
        limit: usize,
    }
    impl Ctx<'_> {
        fn free(&self, s: u32, xc: usize, yc: usize) -> bool {
            !self.own[s as usize][xc][yc] && !self.hit[s as usize][xc][yc]
        }
        /// Every unused q whose y-cells are free in p's x-cells at every depth s = 1..l-1.
        fn candidates(&self, p: usize, cell: &dyn Fn(usize, u32) -> usize) -> Vec<usize> {
            let l = self.l;
            if self.scan {
                return (0..self.n)
                    .filter(|&q| !self.used[q] && (1..l).all(|s| self.free(s, p & ((1 << s) - 1), cell(q, s))))
                    .collect();
            }
            // Depth d of the walk fixes y digit d-1: the condition of s = l - d.
            let mut out = vec![];
            let mut stack = vec![(0usize, 0u32)];
            while let Some((v, d)) = stack.pop() {
                if d == l - 1 {
                    let q = self.owner[v] as usize;
                    if !self.used[q] {
                        out.push(q);
                    }
                    continue;
                }
                for bit in 0..2 {
                    let w = v | bit << d;
                    let s = l - (d + 1);
                    if self.free(s, p & ((1 << s) - 1), w) {
                        stack.push((w, d + 1));
                    }
                }
            }
            out
        }
    }
    fn dfs(c: &mut Ctx<'_>, p: usize, cell: &dyn Fn(usize, u32) -> usize) {
        if c.out.len() >= c.limit {
            return;
        }
        if p == c.n {
            c.out.push(c.rho.clone());
            return;
        }
        for q in c.candidates(p, cell) {
            c.used[q] = true;
            c.rho.push(q as u32);
            for s in 1..c.l {
                c.hit[s as usize][p & ((1 << s) - 1)][cell(q, s)] = true;
            }
            dfs(c, p + 1, cell);
            for s in 1..c.l {
                c.hit[s as usize][p & ((1 << s) - 1)][cell(q, s)] = false;
            }
            c.rho.pop();
            c.used[q] = false;
        }
    }
    let mut ctx = Ctx { l, n, scan, own: &own, owner: &owner, hit, used: vec![false; n], rho: vec![], out: vec![], limit };
    // The recursion is n ≤ 2^19 frames deep: a thread with a stack sized for it.
    let handle = std::thread::Builder::new().stack_size(1 << 30);
    let out = std::thread::scope(|sc| {
        handle
            .spawn_scoped(sc, || {
                dfs(&mut ctx, 0, &cell);
                ctx.out
            })
            .expect("spawn")
            .join()
            .expect("join")
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::sequence::prefix_quality;
    use proptest::prelude::*;

    /// Slow farthest distance: every integer position of both closed intervals.
    fn farthest_slow(a: u64, wa: u64, b: u64, wb: u64, g: u64) -> u64 {
        let mut best = 0;
        for x in a..=a + wa {
            for y in b..=b + wb {
                let t = (y + 4 * g - x) % g;
                best = best.max(t.min(g - t));
            }
        }
        best
    }

    proptest! {
        #[test]
        fn farthest_matches_a_scan(cg in 2u32..7, a in 0u64..64, b in 0u64..64, ka in 0u32..7, kb in 0u32..7) {
            let g = 1u64 << cg;
            let (wa, wb) = (1u64 << (cg - ka.min(cg)), 1u64 << (cg - kb.min(cg)));
            let (a, b) = ((a % g) / wa * wa, (b % g) / wb * wb);
            prop_assert_eq!(farthest(a, wa, b, wb, g), farthest_slow(a, wa, b, wb, g));
        }
    }

    /// The flips of an Owen scramble, in the search's node order, read from its 32-bit points
    /// (label order); its points at the cell centres.
    fn flips_of(s: &SequenceBound, pts: &[[u32; 2]]) -> Vec<u32> {
        s.nodes
            .iter()
            .map(|v| {
                let j = v.members[0] as usize;
                (pts[j][v.axis] >> (31 - v.depth)) & 1 ^ (s.digits[v.axis][j] >> v.depth) & 1
            })
            .collect()
    }

    fn random_scramble(m: u32, seed: u64) -> Vec<[u32; 2]> {
        // Owen scramble of Sobol' with random flips on every node (nodes keyed by unscrambled prefix).
        let mut rng = seed | 1;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        let n = 1u32 << m;
        let mut flips = std::collections::HashMap::new();
        (0..n)
            .map(|j| {
                let u = [j, sobol_y_digits(j, m)];
                let mut p = [0u32; 2];
                for a in 0..2 {
                    for d in 0..32u32 {
                        let key = (a, d, (u[a] as u64 & ((1u64 << d) - 1)) as u32);
                        let f = *flips.entry(key).or_insert_with(|| (next() & 1) as u32);
                        p[a] |= (((u[a] >> d.min(31)) & 1 & (d < m) as u32) ^ f) << (31 - d);
                    }
                }
                p
            })
            .collect()
    }

    /// Smallest r_k over k = 1..m.
    fn min_r(pts: &[[u32; 2]]) -> f64 {
        let s = prefix_quality(pts);
        s.iter().map(|&v| v as f64 * 3f64.sqrt() / 2.0 / 2f64.powi(64)).fold(f64::INFINITY, f64::min)
    }

    /// Soundness: the search never cuts a real sequence. Following the flips of random Owen
    /// scrambles (after the symmetry that fixes two flips per axis), the branch survives to a
    /// leaf at any target below the sequence's own smallest r_k.
    #[test]
    fn real_sequences_are_never_cut() {
        for seed in 1..40u64 {
            let m = 2 + (seed % 4) as u32;
            let mut pts = random_scramble(m, seed);
            // Use the symmetries to make the fixed flips 0 (translate by 1/2, reflect).
            for a in 0..2 {
                if pts[0][a] >> 31 == 1 {
                    pts.iter_mut().for_each(|p| p[a] ^= 1 << 31);
                }
                if (pts[0][a] >> 30) & 1 == 1 {
                    pts.iter_mut().for_each(|p| p[a] = !p[a] ^ (1 << 31));
                }
            }
            let r = min_r(&pts);
            let target = format!("{:.6}", (r * 0.999999 * 1e6).floor().max(1.0) / 1e6);
            for cells in m..m + 3 {
                let s = SequenceBound::new(m, &target, cells).unwrap();
                let flips = flips_of(&s, &pts);
                let mut st = State::new(&s);
                for (v, &f) in flips.iter().enumerate() {
                    assert!(f == 0 || !s.fixed(v), "seed {seed}: fixed flip not 0");
                    st.apply(v, f);
                    assert!(st.members_ok(v), "seed {seed} m {m} cells {cells}: cut at node {v} (r = {r}, target {target})");
                }
            }
        }
    }

    /// Completeness against brute force: for tiny m every flip assignment is tried and every pair
    /// checked from scratch; a leaf exists exactly when the search finds one.
    #[test]
    fn leaves_match_brute_force() {
        for (m, cells) in [(2u32, 2u32), (2, 3), (3, 3)] {
            for target in ["0.3", "0.5", "0.6", "0.7", "0.8", "0.9", "0.95"] {
                let s = SequenceBound::new(m, target, cells).unwrap();
                let nv = s.len();
                let mut exists = false;
                'all: for bits in 0u64..1 << nv {
                    let flips: Vec<u32> = (0..nv).map(|v| ((bits >> v) & 1) as u32).collect();
                    if (0..nv).any(|v| s.fixed(v) && flips[v] == 1) {
                        continue;
                    }
                    let mut st = State::new(&s);
                    for (v, &f) in flips.iter().enumerate() {
                        st.apply(v, f);
                    }
                    let n = 1usize << m;
                    for i in 0..n {
                        for j in 0..i {
                            if !st.pair_ok(i, j) {
                                continue 'all;
                            }
                        }
                    }
                    exists = true;
                    break;
                }
                let found = s.run_shard(&[], 1, &StopToken::new()).best.is_some();
                assert_eq!(found, exists, "m {m} cells {cells} target {target}");
            }
        }
    }

    #[test]
    fn sixteen_points_cannot_all_reach_08_and_a_leaf_is_a_sequence() {
        let s = SequenceBound::new(4, "0.8", 5).unwrap();
        assert!(s.run_shard(&[], 1, &StopToken::new()).best.is_none());
        let s = SequenceBound::new(4, "0.6", 6).unwrap();
        let leaf = s.run_shard(&[], 1, &StopToken::new());
        let pts = s.realize(&leaf.optima[0]).unwrap();
        let flat: Vec<u32> = pts.iter().flat_map(|p| [p[0], p[1]]).collect();
        assert!(crate::sequence::bad_blocks(&flat, 32, 4).iter().all(|b| b.is_none()));
    }

    #[test]
    fn pairings_are_forced_to_the_sobol_xor() {
        for l in 2..=10u32 {
            let sols = forced_pairings(l, 4).unwrap();
            assert_eq!(sols.len(), 1, "level {l}");
            let w = sols[0][0];
            assert!(sols[0].iter().enumerate().all(|(p, &q)| q == p as u32 ^ w));
            // w is the y-image of column l-1 of Sobol's matrix without its last digit.
            let col = sobol_y_digits(1 << (l - 1), l) & ((1 << (l - 1)) - 1);
            assert_eq!(sobol_y_digits(w, l - 1), col, "level {l}");
        }
    }

    #[test]
    fn the_digit_walk_finds_what_the_scan_finds() {
        for l in 2..=9u32 {
            for limit in [1, 4] {
                assert_eq!(pairings(l, limit, false).unwrap(), pairings(l, limit, true).unwrap(), "level {l}");
            }
        }
    }

    #[test]
    fn bad_input() {
        assert!(SequenceBound::new(1, "0.5", 4).is_err());
        assert!(SequenceBound::new(4, "0.5", 3).is_err());
        assert!(SequenceBound::new(4, "abc", 5).is_err());
        assert!(SequenceBound::new(4, "1.5", 5).is_err());
        assert!(SequenceBound::new(4, "0.1234567", 5).is_err());
        assert!(forced_pairings(1, 1).is_err());
        assert!(forced_pairings(MAX_LEVEL + 1, 1).is_err());
    }
}
