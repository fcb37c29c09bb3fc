//! L2 discrepancies (L2-star, centered, wrap-around, mixture) exactly as `scipy.stats.qmc.discrepancy`
//! defines them, in O(n log n) for s ≤ 2 and O(n log² n) for s = 3 instead of O(n²).
//!
//! # What is computed
//! With n points x_i in [0,1)^s, w(t) = |t − ½| and d = |x_ik − x_jk| (scipy's `_qmc_cy.pyx`, iterative = False):
//! - CD  = (13/12)^s − 2/n Σ_i Π_k (1 + ½w(x_ik) − ½w(x_ik)²) + 1/n² Σ_{i,j} Π_k (1 + ½w(x_ik) + ½w(x_jk) − ½d)
//! - WD  = −(4/3)^s + 1/n² Σ_{i,j} Π_k (3/2 − d + d²)
//! - MD  = (19/12)^s − 2/n Σ_i Π_k (5/3 − ¼w − ¼w²) + 1/n² Σ_{i,j} Π_k (15/8 − ¼w(x_ik) − ¼w(x_jk) − ¾d + ½d²)
//! - L2-star = sqrt(3^−s − 2^(1−s)/n Σ_i Π_k (1 − x_ik²) + 1/n² Σ_{i,j} Π_k (1 − max(x_ik, x_jk)))
//!
//! (the sums over (i, j) run over all ordered pairs, i = j included). CD, WD and MD are returned
//! without a square root, L2-star with one, as scipy does.
//!
//! # How
//! Per coordinate the pair kernel is symmetric and, for x ≤ y, a bilinear form φ(x)ᵀ C φ(y) in at
//! most three features φ (for x > y it is φ(x)ᵀ Cᵀ φ(y)). So for a point j the pair term with a
//! partner i is φ(x_i)·P(x_j) if x_i ≤ x_j and φ(x_i)·Q(x_j) otherwise (P = Cφ, Q = Cᵀφ). On a tie
//! both forms agree, so ties may be put on either side: ranks break them by index. Sort by
//! coordinate 1; then Σ_{i<j} K = Σ_j Σ_T coef_T(j) · L_T(j) over the subsets T of the other
//! coordinates, where L_T(j) sums the tensor φ1(x_i1)⊗φ2(x_i2)⊗… over the i before j that are ≤ x_j
//! in every coordinate of T, and coef_T(j) = P1 ⊗ (D_k = P_k − Q_k for k in T, Q_k otherwise).
//! L_∅ is a running sum; L_{k} is a Fenwick tree over coordinate k's ranks in one pass in
//! coordinate-1 order (n log n) — for it only two features of coordinate k matter, since the two
//! branches of a kernel differ by a multiple of x − y, so D has two non-zero entries; L_{2,3} is a
//! 3-D dominance sum: divide and conquer on the order, merging by the rank of coordinate 2, a
//! Fenwick tree over the rank of coordinate 3 in the cross step (n log² n, in parallel). For s ≥ 4
//! the pairs are summed directly (O(n²), rayon). Memory: 16·W·n bytes per tensor array or tree
//! (W ≤ 9 for s = 2, ≤ 27 for s = 3).
//!
//! # Accuracy (the guarantee)
//! Features are evaluated in double-double (≈106 bits) and each point's tensor is rounded once
//! to fixed point: i128 in units of 2^−(126 − bits(n)) (≤ 2^−103 for n < 2^23). Every sum of these
//! integers is exact, so no cancellation can happen there and the result does not depend on the
//! order or the number of threads. The coefficients and all remaining sums are double-double.
//! With the features ≤ 1 and the coefficient vectors of 1-norm ≤ 13, the pair sum divided by n²
//! is off by at most ≈ 2^12·2^−103 (tensor rounding) + 2^17·2^−104 (double-double products)
//! < 2^−86 ≈ 1.3·10^−26, for s ≤ 3 and n < 2^23; the direct path (s ≥ 4) has exact f64 factors on the
//! 2^−24 grid (double-double factors otherwise) and double-double products and sums, < 10^−28.
//! So the value before the final rounding to f64 (and L2-star's square root) is exact to
//! 10^−25 absolute: far below any discrepancy met in practice (≈10^−12 for a 2^20-point net) and
//! below scipy's own rounding error (≈ 10^−16·n for its plain double sums of n² terms), which is
//! why the tests compare with exact rational values rather than with scipy alone. Grid points
//! a/2^m (m ≤ 32) are exact in f64, so they take the same path.

use crate::{bail, Result};
use rayon::prelude::*;

mod dd;
pub use dd::Dd;

/// The four discrepancies of `scipy.stats.qmc.discrepancy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    L2Star,
    Centered,
    WrapAround,
    Mixture,
}

pub const METHODS: [Method; 4] = [Method::L2Star, Method::Centered, Method::WrapAround, Method::Mixture];

impl Method {
    /// scipy's name of the method.
    pub fn name(self) -> &'static str {
        match self {
            Method::L2Star => "L2-star",
            Method::Centered => "CD",
            Method::WrapAround => "WD",
            Method::Mixture => "MD",
        }
    }

    pub fn from_name(name: &str) -> Result<Method> {
        match METHODS.iter().find(|m| m.name() == name) {
            Some(&m) => Ok(m),
            None => bail!("unknown discrepancy method '{name}' (one of L2-star, CD, WD, MD)"),
        }
    }

    /// Features φ(x) (unused entries 0), each of size ≤ 1, and C with K(x, y) = φ(x)ᵀ C φ(y) for x ≤ y.
    fn features(self, x: f64) -> [Dd; 3] {
        let w = Dd::diff(x, 0.5).abs();
        let xd = Dd::from_f64(x);
        match self {
            // K = 1 − y
            Method::L2Star => [Dd::ONE, xd, Dd::ZERO],
            // K = 1 + u(x) + u(y) − y, u = (x + w)/2 (scipy's 1 + w(x)/2 + w(y)/2 − (y − x)/2)
            Method::Centered => [Dd::ONE, (xd + w).mul_f64(0.5), xd],
            // K = 3/2 + x − y + x² − 2xy + y²
            Method::WrapAround => [Dd::ONE, xd, Dd::prod(x, x)],
            // K = 15/8 + h(x) + h(y) + ¾x − ¾y − xy, h = x²/2 − w/4
            Method::Mixture => [Dd::ONE, xd, Dd::prod(x, x).mul_f64(0.5) - w.mul_f64(0.25)],
        }
    }

    /// The two features on which D = (C − Cᵀ)φ can be non-zero: the kernel's two branches differ
    /// by a multiple of x − y, so the dominance sums need only these two.
    fn dsel(self) -> [usize; 2] {
        match self {
            Method::Centered => [0, 2],
            _ => [0, 1],
        }
    }

    fn matrix(self) -> (usize, [[f64; 3]; 3]) {
        match self {
            Method::L2Star => (2, [[1.0, -1.0, 0.0], [0.0; 3], [0.0; 3]]),
            Method::Centered => (3, [[1.0, 1.0, -1.0], [1.0, 0.0, 0.0], [0.0; 3]]),
            Method::WrapAround => (3, [[1.5, -1.0, 1.0], [1.0, -2.0, 0.0], [1.0, 0.0, 0.0]]),
            Method::Mixture => (3, [[1.875, -0.75, 1.0], [0.75, -1.0, 0.0], [1.0, 0.0, 0.0]]),
        }
    }

    /// The pair kernel of one coordinate, directly from scipy's formula (the reference).
    #[inline]
    fn kernel(self, x: f64, y: f64) -> Dd {
        let d = Dd::diff(x, y).abs();
        match self {
            Method::L2Star => Dd::ONE - Dd::from_f64(x.max(y)),
            Method::Centered => {
                let (wx, wy) = (Dd::diff(x, 0.5).abs(), Dd::diff(y, 0.5).abs());
                Dd::ONE + (wx + wy - d).mul_f64(0.5)
            }
            Method::WrapAround => Dd::from_f64(1.5) - d + d * d,
            Method::Mixture => {
                let (wx, wy) = (Dd::diff(x, 0.5).abs(), Dd::diff(y, 0.5).abs());
                Dd::from_f64(1.875) - (wx + wy).mul_f64(0.25) - d.mul_f64(0.75) + (d * d).mul_f64(0.5)
            }
        }
    }

    /// The single-point term of one coordinate (none for WD).
    #[inline]
    fn single(self, x: f64) -> Dd {
        let w = Dd::diff(x, 0.5).abs();
        match self {
            Method::L2Star => Dd::ONE - Dd::prod(x, x),
            Method::Centered => Dd::ONE + (w - w * w).mul_f64(0.5),
            Method::WrapAround => Dd::ZERO,
            Method::Mixture => Dd::from_f64(5.0) / Dd::from_f64(3.0) - (w + w * w).mul_f64(0.25),
        }
    }

    /// The discrepancy from Σ_i Π single and Σ_{i,j} Π kernel (all ordered pairs).
    fn finish(self, s: usize, n: usize, single: Dd, pairs: Dd) -> f64 {
        let nd = Dd::from_f64(n as f64);
        let p = pairs / (nd * nd);
        let frac = |a: f64, b: f64| (Dd::from_f64(a) / Dd::from_f64(b)).powi(s);
        match self {
            Method::L2Star => {
                let c = Dd::from_f64(2f64.powi(1 - s as i32));
                (frac(1.0, 3.0) - c * single / nd + p).sqrt().to_f64()
            }
            Method::Centered => (frac(13.0, 12.0) - single.mul_f64(2.0) / nd + p).to_f64(),
            Method::WrapAround => (p - frac(4.0, 3.0)).to_f64(),
            Method::Mixture => (frac(19.0, 12.0) - single.mul_f64(2.0) / nd + p).to_f64(),
        }
    }
}

fn check(points: &[f64], s: usize) -> Result<usize> {
    if s == 0 || !points.len().is_multiple_of(s) {
        bail!("points must have shape (n, s) with s ≥ 1");
    }
    let n = points.len() / s;
    if n == 0 {
        bail!("the discrepancy needs at least one point");
    }
    if n >= 1 << 31 {
        bail!("at most 2^31 − 1 points, got {n}");
    }
    if let Some(x) = points.iter().find(|x| !(0.0..1.0).contains(*x)) {
        bail!("coordinates must lie in [0, 1), got {x}");
    }
    Ok(n)
}

/// The discrepancy of n points in [0,1)^s (row-major, n·s values), `method` as in scipy.
pub fn discrepancy(points: &[f64], s: usize, method: Method) -> Result<f64> {
    let n = check(points, s)?;
    let pts: Vec<f64> = points.iter().map(|&x| x + 0.0).collect(); // −0 → +0
    let below = || if s <= 3 { pair_sum_fast(&pts, s, method) } else { pair_sum_direct(&pts, s, method) };
    let (single, (diag, below)) =
        rayon::join(|| single_sum(&pts, s, method), || rayon::join(|| diagonal_sum(&pts, s, method), below));
    Ok(method.finish(s, n, single, diag + below.mul_f64(2.0)))
}

/// Several methods at once (in parallel).
pub fn discrepancies(points: &[f64], s: usize, methods: &[Method]) -> Result<Vec<f64>> {
    check(points, s)?;
    methods.par_iter().map(|&m| discrepancy(points, s, m)).collect()
}

/// Integer points on the 2^m grid (coordinate a means a/2^m, exact in f64).
pub fn grid_to_f64(points: &[u32], m: u32) -> Result<Vec<f64>> {
    crate::check_m(m)?;
    let scale = 0.5f64.powi(m as i32);
    if let Some(&a) = points.iter().find(|&&a| m < 32 && a >> m != 0) {
        bail!("coordinate {a} is off the 2^{m} grid");
    }
    Ok(points.iter().map(|&a| a as f64 * scale).collect())
}

/// The reference: every pair summed directly in double-double (O(n²), rayon); any s.
pub fn discrepancy_direct(points: &[f64], s: usize, method: Method) -> Result<f64> {
    let n = check(points, s)?;
    let single = single_sum(points, s, method);
    let diag = diagonal_sum(points, s, method);
    let below = pair_sum_direct(points, s, method);
    Ok(method.finish(s, n, single, diag + below.mul_f64(2.0)))
}

/// Sums of per-point terms in fixed chunks, added in chunk order (so independent of threads).
fn chunked_sum(n: usize, f: impl Fn(usize) -> Dd + Sync) -> Dd {
    const CHUNK: usize = 2048;
    let parts: Vec<Dd> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).fold(Dd::ZERO, |a, i| a + f(i)))
        .collect();
    parts.into_iter().fold(Dd::ZERO, |a, b| a + b)
}

fn single_sum(pts: &[f64], s: usize, method: Method) -> Dd {
    if method == Method::WrapAround {
        return Dd::ZERO;
    }
    chunked_sum(pts.len() / s, |i| pts[i * s..(i + 1) * s].iter().fold(Dd::ONE, |a, &x| a * method.single(x)))
}

fn diagonal_sum(pts: &[f64], s: usize, method: Method) -> Dd {
    chunked_sum(pts.len() / s, |i| pts[i * s..(i + 1) * s].iter().fold(Dd::ONE, |a, &x| a * method.kernel(x, x)))
}

/// Σ_{i<j} Π_k K(x_ik, x_jk), directly. On the 2^-24 grid (every net here) each factor is exact
/// in f64 (see `kernel_f64`), so only the product and the sum need double-double.
fn pair_sum_direct(pts: &[f64], s: usize, method: Method) -> Dd {
    let n = pts.len() / s;
    let grid = pts.iter().all(|&x| (x * GRID).fract() == 0.0);
    chunked_sum(n, |j| {
        let pj = &pts[j * s..(j + 1) * s];
        let mut acc = Acc::default();
        for i in 0..j {
            let pi = &pts[i * s..(i + 1) * s];
            let term = if grid {
                let k0 = method.kernel_f64(pi[0], pj[0]);
                pi[1..].iter().zip(&pj[1..]).fold(Dd::from_f64(k0), |p, (&x, &y)| p.mul_f64(method.kernel_f64(x, y)))
            } else {
                pi.iter().zip(pj).fold(Dd::ONE, |p, (&x, &y)| p * method.kernel(x, y))
            };
            acc.add(term);
        }
        acc.get()
    })
}

/// 2^24: on multiples of 2^-24 in [0,1) every intermediate of `kernel_f64` has ≤ 52 significant bits.
const GRID: f64 = 16_777_216.0;

impl Method {
    /// The pair kernel in plain f64: exact when x, y are multiples of 2^-24 (d, w exact; d² a
    /// multiple of 2^-48 below 1; every sum a multiple of 2^-49 below 4).
    #[inline]
    fn kernel_f64(self, x: f64, y: f64) -> f64 {
        let d = (x - y).abs();
        match self {
            Method::L2Star => 1.0 - x.max(y),
            Method::Centered => 1.0 + 0.5 * (x - 0.5).abs() + 0.5 * (y - 0.5).abs() - 0.5 * d,
            Method::WrapAround => 1.5 - d + d * d,
            Method::Mixture => 1.875 - 0.25 * (x - 0.5).abs() - 0.25 * (y - 0.5).abs() - 0.75 * d + 0.5 * (d * d),
        }
    }
}

/// A running sum of double-double terms: an exact two-sum on the high parts, the low parts and
/// the rounding errors collected in f64 (their own error is ~2^-53 of a 2^-53-sized remainder).
#[derive(Default, Clone, Copy)]
struct Acc {
    hi: f64,
    lo: f64,
}

impl Acc {
    #[inline]
    fn add(&mut self, t: Dd) {
        let s = self.hi + t.hi;
        let bb = s - self.hi;
        self.lo += ((self.hi - (s - bb)) + (t.hi - bb)) + t.lo;
        self.hi = s;
    }

    fn get(self) -> Dd {
        Dd::from_f64(self.hi) + Dd::from_f64(self.lo)
    }
}

/// Fixed-point units: values v stored as round(v · 2^shift) in i128, with n·2^shift < 2^126.
#[derive(Clone, Copy)]
struct Fixed {
    scale: f64,
    inv: f64,
}

impl Fixed {
    fn for_n(n: usize) -> Fixed {
        let bits = usize::BITS - n.leading_zeros(); // n < 2^bits
        let shift = 126 - bits as i32;
        Fixed { scale: 2f64.powi(shift), inv: 0.5f64.powi(shift) }
    }

    /// round-toward-zero(v · 2^shift) per part, without the slow f64 ↔ i128 library calls:
    /// each part is split exactly at 2^63 into two f64 that fit an i64.
    #[inline]
    fn to_fixed(self, v: Dd) -> i128 {
        let part = |y: f64| -> i128 {
            let top = (y * (1.0 / 9_223_372_036_854_775_808.0)) as i64; // truncated; |y| < 2^125, so |top| < 2^62
            let rem = y - top as f64 * 9_223_372_036_854_775_808.0; // exact, |rem| < 2^63
            ((top as i128) << 63) + rem as i64 as i128
        };
        part(v.hi * self.scale) + part(v.lo * self.scale)
    }

    /// The exact value of v (three 52-bit limbs, each exact in f64), times 2^−shift.
    #[inline]
    fn to_dd(self, v: i128) -> Dd {
        const M: i128 = (1 << 52) - 1;
        let l0 = (v & M) as i64 as f64;
        let l1 = ((v >> 52) & M) as i64 as f64 * 4_503_599_627_370_496.0; // 2^52
        let l2 = (v >> 104) as i64 as f64 * 20_282_409_603_651_670_423_947_251_286_016.0; // 2^104
        let d = Dd::diff(l2, -l1) + Dd::from_f64(l0);
        Dd { hi: d.hi * self.inv, lo: d.lo * self.inv }
    }
}

/// Ranks 0..n of values ≥ +0 (whose f64 bit patterns sort like the numbers), ties broken by position.
fn ranks(vals: &[f64]) -> Vec<u32> {
    let mut keys: Vec<(u64, u32)> = vals.iter().enumerate().map(|(p, x)| (x.to_bits(), p as u32)).collect();
    keys.par_sort_unstable();
    let mut r = vec![0u32; vals.len()];
    for (k, &(_, p)) in keys.iter().enumerate() {
        r[p as usize] = k as u32;
    }
    r
}

/// Σ_{i<j} Π_k K for s = 1, 2, 3 (see the module doc).
fn pair_sum_fast(pts: &[f64], s: usize, method: Method) -> Dd {
    let (nf, c) = method.matrix();
    let active = (0..nf).filter(|&a| c[a].iter().any(|&v| v != 0.0)).count(); // rows used for coordinate 1
    let w = active * nf.pow(s as u32 - 1);
    let w2 = if s == 2 { 2 * active } else { 1 }; // the s = 2 dominance tensor φ1[active] ⊗ φ2[dsel]
    macro_rules! go {
        ($(($w:literal, $w2:literal))*) => {
            match (w, w2) {
                $(($w, $w2) => Fast::<$w, $w2>::new(pts, s, method, active).pair_sum(),)*
                _ => unreachable!("tensor widths {w}, {w2}"),
            }
        };
    }
    go!((1, 1) (2, 1) (3, 1) (2, 2) (6, 4) (9, 6) (4, 1) (18, 1) (27, 1))
}

/// The points in coordinate-1 order with their ranks, and the per-point tensors and coefficients.
struct Fast<const W: usize, const W2: usize> {
    s: usize,
    n: usize,
    nf: usize,
    active: usize,
    method: Method,
    c: [[f64; 3]; 3],
    fx: Fixed,
    cols: Vec<Vec<f64>>,
    rk: Vec<Vec<u32>>,
}

impl<const W: usize, const W2: usize> Fast<W, W2> {
    fn new(pts: &[f64], s: usize, method: Method, active: usize) -> Self {
        let n = pts.len() / s;
        let (nf, c) = method.matrix();
        // Coordinate-1 order (ties in any order: both kernel forms agree on them).
        let order = {
            let mut keys: Vec<(u64, u32)> = (0..n).map(|i| (pts[i * s].to_bits(), i as u32)).collect();
            keys.par_sort_unstable();
            keys
        };
        let cols: Vec<Vec<f64>> = (0..s).map(|k| order.iter().map(|&(_, i)| pts[i as usize * s + k]).collect()).collect();
        let rk: Vec<Vec<u32>> = (1..s).map(|k| ranks(&cols[k])).collect();
        Fast { s, n, nf, active, method, c, fx: Fixed::for_n(n), cols, rk }
    }

    /// The point's tensor φ1[active] ⊗ φ2 ⊗ φ3 in fixed point (last coordinate fastest).
    fn leaf(&self, p: usize) -> [i128; W] {
        let mut f = [[Dd::ZERO; 3]; 3];
        for (fk, col) in f.iter_mut().zip(&self.cols[..self.s]) {
            *fk = self.method.features(col[p]);
        }
        let mut t = [0i128; W];
        for (idx, v) in t.iter_mut().enumerate() {
            let (mut rest, mut prod) = (idx, Dd::ONE);
            for k in (1..self.s).rev() {
                prod = prod * f[k][rest % self.nf];
                rest /= self.nf;
            }
            *v = self.fx.to_fixed(prod * f[0][rest]);
        }
        t
    }

    /// Per coordinate of point p: P = Cφ (partner ≤), Q = Cᵀφ (partner >), D = P − Q.
    #[allow(clippy::needless_range_loop)] // the indices are the matrix entries' (a, b)
    fn pqd(&self, k: usize, p: usize) -> [[Dd; 3]; 3] {
        let f = self.method.features(self.cols[k][p]);
        let times = |v: Dd, c: f64| if c == 1.0 { v } else if c == -1.0 { -v } else { v.mul_f64(c) };
        let mut out = [[Dd::ZERO; 3]; 3];
        for a in 0..self.nf {
            for b in 0..self.nf {
                if self.c[a][b] != 0.0 {
                    out[0][a] = out[0][a] + times(f[b], self.c[a][b]);
                }
                if self.c[b][a] != 0.0 {
                    out[1][a] = out[1][a] + times(f[b], self.c[b][a]);
                }
            }
            out[2][a] = out[0][a] - out[1][a];
        }
        out
    }

    /// Σ_idx vals[idx] · v0[a] v1[c] v2[e] (idx = (a, c, e), last coordinate fastest).
    fn contract(&self, vals: &[i128; W], vecs: &[[Dd; 3]; 3]) -> Dd {
        let mut buf = [Dd::ZERO; W];
        for (b, &v) in buf.iter_mut().zip(vals) {
            *b = self.fx.to_dd(v);
        }
        let mut len = W;
        for k in (1..self.s).rev() {
            len /= self.nf;
            for g in 0..len {
                let mut a = Dd::ZERO;
                for e in 0..self.nf {
                    if vecs[k][e].hi != 0.0 {
                        a = a + buf[g * self.nf + e] * vecs[k][e];
                    }
                }
                buf[g] = a;
            }
        }
        (0..self.active).fold(Dd::ZERO, |a, i| a + buf[i] * vecs[0][i])
    }

    fn pair_sum(&self) -> Dd {
        let leaves: Vec<[i128; W]> = (0..self.n).into_par_iter().map(|p| self.leaf(p)).collect();
        match self.s {
            1 => self.with_prefix(&leaves, |p, pre| self.contract(pre, &[self.pqd(0, p)[0], [Dd::ZERO; 3], [Dd::ZERO; 3]])),
            2 => {
                // The Fenwick pass is sequential integer work; the contractions run in parallel.
                let ly = self.dominance_2d();
                let ds = self.method.dsel();
                self.with_prefix(&leaves, |p, pre| {
                    let (p1, q2) = (self.pqd(0, p)[0], self.pqd(1, p));
                    let dom = (0..W2).fold(Dd::ZERO, |a, i| a + self.fx.to_dd(ly[p][i]) * p1[i / 2] * q2[2][ds[i % 2]]);
                    self.contract(pre, &[p1, q2[1], [Dd::ZERO; 3]]) + dom
                })
            }
            _ => {
                let (a, b) = rayon::join(|| self.sweep(&leaves), || self.full_dominance_term(&leaves));
                a + b
            }
        }
    }

    /// Σ_p f(p, Σ_{i<p} leaves[i]) in fixed chunks (in parallel, the same result for any threads).
    #[allow(clippy::needless_range_loop)] // p is the point's rank, the chunk's range
    fn with_prefix(&self, leaves: &[[i128; W]], f: impl Fn(usize, &[i128; W]) -> Dd + Sync) -> Dd {
        const CHUNK: usize = 2048;
        let chunks = self.n.div_ceil(CHUNK);
        let sums: Vec<[i128; W]> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut run = [0i128; W];
                for l in &leaves[c * CHUNK..((c + 1) * CHUNK).min(self.n)] {
                    add_to(&mut run, l);
                }
                run
            })
            .collect();
        let mut starts = vec![[0i128; W]; chunks];
        for c in 1..chunks {
            starts[c] = starts[c - 1];
            add_to(&mut starts[c], &sums[c - 1]);
        }
        let parts: Vec<Dd> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut run = starts[c];
                let mut acc = Acc::default();
                for p in c * CHUNK..((c + 1) * CHUNK).min(self.n) {
                    acc.add(f(p, &run));
                    add_to(&mut run, &leaves[p]);
                }
                acc.get()
            })
            .collect();
        parts.into_iter().fold(Dd::ZERO, |a, b| a + b)
    }

    /// ly[p] = Σ φ1[active] ⊗ φ2[dsel] of the i < p with rank2[i] < rank2[p]: one Fenwick pass
    /// (the tensors are made on the fly; the pass is sequential, the memory traffic is its cost).
    fn dominance_2d(&self) -> Vec<[i128; W2]> {
        let n = self.n;
        let ds = self.method.dsel();
        let leaves: Vec<[i128; W2]> = (0..n)
            .into_par_iter()
            .map(|p| {
                let (f1, f2) = (self.method.features(self.cols[0][p]), self.method.features(self.cols[1][p]));
                std::array::from_fn(|i| self.fx.to_fixed(f1[i / 2] * f2[ds[i % 2]]))
            })
            .collect();
        let mut tree = vec![[0i128; W2]; n + 1];
        let mut out = vec![[0i128; W2]; n];
        for p in 0..n {
            let rank = self.rk[0][p] as usize;
            let mut r = rank;
            while r > 0 {
                add_to(&mut out[p], &tree[r]);
                r &= r - 1;
            }
            r = rank + 1;
            while r <= n {
                add_to(&mut tree[r], &leaves[p]);
                r += r & r.wrapping_neg();
            }
        }
        out
    }

    /// s = 3, one pass in coordinate-1 order: the terms T = ∅ (running sum) and T = {2}, {3} (a
    /// Fenwick tree over that coordinate's ranks), contracted on the fly (no per-point storage).
    #[allow(clippy::needless_range_loop)] // p is the point's rank in the sweep
    fn sweep(&self, leaves: &[[i128; W]]) -> Dd {
        let n = self.n;
        let mut trees: Vec<Vec<[i128; W]>> = (1..self.s).map(|_| vec![[0i128; W]; n + 1]).collect();
        let mut run = [0i128; W];
        let mut acc = Acc::default();
        let mut l = [0i128; W];
        for p in 0..n {
            let p1 = self.pqd(0, p)[0];
            let mut per = [[[Dd::ZERO; 3]; 3]; 2];
            for k in 1..self.s {
                per[k - 1] = self.pqd(k, p);
            }
            let mut vecs = [p1, [Dd::ZERO; 3], [Dd::ZERO; 3]];
            for k in 1..self.s {
                vecs[k] = per[k - 1][1];
            }
            acc.add(self.contract(&run, &vecs));
            for (t, tree) in trees.iter().enumerate() {
                l.fill(0);
                let mut r = self.rk[t][p] as usize;
                while r > 0 {
                    add_to(&mut l, &tree[r]);
                    r &= r - 1;
                }
                let saved = vecs[t + 1];
                vecs[t + 1] = per[t][2];
                acc.add(self.contract(&l, &vecs));
                vecs[t + 1] = saved;
            }
            let leaf = &leaves[p];
            add_to(&mut run, leaf);
            for (t, tree) in trees.iter_mut().enumerate() {
                let mut r = self.rk[t][p] as usize + 1;
                while r <= n {
                    add_to(&mut tree[r], leaf);
                    r += r & r.wrapping_neg();
                }
            }
        }
        acc.get()
    }

    /// s = 3, T = {2, 3}: 3-D dominance sums (divide and conquer + Fenwick), then P1 ⊗ D2 ⊗ D3.
    fn full_dominance_term(&self, leaves: &[[i128; W]]) -> Dd {
        let acc = dominance(leaves, &self.rk[0], &self.rk[1]);
        chunked_sum(self.n, |p| {
            let vecs = [self.pqd(0, p)[0], self.pqd(1, p)[2], self.pqd(2, p)[2]];
            self.contract(&acc[p], &vecs)
        })
    }
}

#[inline]
fn add_to<const W: usize>(a: &mut [i128; W], b: &[i128; W]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

/// acc[j] = Σ leaves[i] over i < j with k2[i] < k2[j] and k3[i] < k3[j]: divide and conquer on
/// positions, merging by k2; the cross step queries a Fenwick tree over the left half's k3.
/// Integer sums: exact and independent of the order and the threads.
fn dominance<const W: usize>(leaves: &[[i128; W]], k2: &[u32], k3: &[u32]) -> Vec<[i128; W]> {
    let n = leaves.len();
    let mut acc = vec![[0i128; W]; n];
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut tmp = vec![0u32; n];
    dominance_rec(leaves, k2, k3, 0, &mut acc, &mut order, &mut tmp);
    acc
}

#[cfg(not(test))]
const PAR_LEN: usize = 1 << 13;
#[cfg(test)]
const PAR_LEN: usize = 64; // exercise the parallel branch on small inputs
const BASE_LEN: usize = 16;

#[allow(clippy::needless_range_loop)] // i < j are ranks within the block
fn dominance_rec<const W: usize>(
    leaves: &[[i128; W]],
    k2: &[u32],
    k3: &[u32],
    lo: usize,
    acc: &mut [[i128; W]],
    order: &mut [u32],
    tmp: &mut [u32],
) {
    let len = order.len();
    let below = |i: usize, j: usize| k2[i] < k2[j] && k3[i] < k3[j];
    if len <= BASE_LEN {
        for j in 0..len {
            for i in 0..j {
                if below(lo + i, lo + j) {
                    add_to(&mut acc[j], &leaves[lo + i]);
                }
            }
        }
        order.sort_unstable_by_key(|&p| k2[p as usize]);
        return;
    }
    let mid = len / 2;
    {
        let (al, ar) = acc.split_at_mut(mid);
        let (ol, or) = order.split_at_mut(mid);
        let (tl, tr) = tmp.split_at_mut(mid);
        if len > PAR_LEN {
            rayon::join(|| dominance_rec(leaves, k2, k3, lo, al, ol, tl), || dominance_rec(leaves, k2, k3, lo + mid, ar, or, tr));
        } else {
            dominance_rec(leaves, k2, k3, lo, al, ol, tl);
            dominance_rec(leaves, k2, k3, lo + mid, ar, or, tr);
        }
    }
    let (ol, or) = order.split_at(mid);
    let right = &mut acc[mid..];
    let base = lo + mid;
    let mut zs: Vec<u32> = ol.iter().map(|&p| k3[p as usize]).collect();
    zs.sort_unstable();
    let mut tree = vec![[0i128; W]; mid + 1];
    let mut p = 0;
    for &q in or {
        while p < mid && k2[ol[p] as usize] < k2[q as usize] {
            let i = ol[p] as usize;
            let mut r = zs.partition_point(|&z| z < k3[i]) + 1;
            while r <= mid {
                add_to(&mut tree[r], &leaves[i]);
                r += r & r.wrapping_neg();
            }
            p += 1;
        }
        let mut r = zs.partition_point(|&z| z < k3[q as usize]);
        let out = &mut right[q as usize - base];
        while r > 0 {
            add_to(out, &tree[r]);
            r &= r - 1;
        }
    }
    // Merge the two k2-sorted halves.
    let (mut a, mut b) = (0, mid);
    for slot in tmp.iter_mut() {
        if b >= len || (a < mid && k2[order[a] as usize] < k2[order[b] as usize]) {
            *slot = order[a];
            a += 1;
        } else {
            *slot = order[b];
            b += 1;
        }
    }
    order.copy_from_slice(tmp);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Exact rationals num/den in i128 (checked: an overflow panics instead of lying).
    #[derive(Clone, Copy, Debug)]
    struct Q(i128, i128);

    fn gcd(a: i128, b: i128) -> i128 {
        if b == 0 {
            a.abs()
        } else {
            gcd(b, a % b)
        }
    }

    impl Q {
        fn new(n: i128, d: i128) -> Q {
            let g = gcd(n, d).max(1);
            Q(n / g, d / g)
        }
        fn add(self, o: Q) -> Q {
            let g = gcd(self.1, o.1);
            let l = (self.1 / g).checked_mul(o.1).unwrap();
            let a = self.0.checked_mul(l / self.1).unwrap();
            let b = o.0.checked_mul(l / o.1).unwrap();
            Q::new(a.checked_add(b).unwrap(), l)
        }
        fn mul(self, o: Q) -> Q {
            let (g1, g2) = (gcd(self.0, o.1).max(1), gcd(o.0, self.1).max(1));
            Q::new((self.0 / g1).checked_mul(o.0 / g2).unwrap(), (self.1 / g2).checked_mul(o.1 / g1).unwrap())
        }
        fn f64(self) -> f64 {
            self.0 as f64 / self.1 as f64
        }
    }

    /// scipy's formulas in exact rational arithmetic, for points a/2^b (a < 2^b).
    fn exact(a: &[u32], s: usize, b: u32, method: Method) -> f64 {
        let n = a.len() / s;
        let x = 1i128 << b; // X = 2^b; coordinate t = a / X
        let w = |a: i128| (2 * a - x).abs(); // w(t) = |2a − X| / (2X)
        // Numerators over the per-coordinate denominators: pair kernels over 8X², singles over 48X².
        let pair = |p: i128, q: i128| -> i128 {
            let d = (p - q).abs();
            match method {
                Method::L2Star => 8 * x * (x - p.max(q)),
                Method::Centered => 8 * x * x + 2 * x * w(p) + 2 * x * w(q) - 4 * x * d,
                Method::WrapAround => 12 * x * x - 8 * x * d + 8 * d * d,
                Method::Mixture => 15 * x * x - x * w(p) - x * w(q) - 6 * x * d + 4 * d * d,
            }
        };
        let single = |p: i128| -> i128 {
            match method {
                Method::L2Star => 48 * (x * x - p * p),
                Method::Centered => 48 * x * x + 12 * x * w(p) - 6 * w(p) * w(p),
                Method::WrapAround => 0,
                Method::Mixture => 80 * x * x - 6 * x * w(p) - 3 * w(p) * w(p),
            }
        };
        let pt = |i: usize| &a[i * s..(i + 1) * s];
        let mut sp = Q(0, 1);
        for i in 0..n {
            for j in 0..n {
                let prod = pt(i).iter().zip(pt(j)).fold(Q(1, 1), |acc, (&p, &q)| acc.mul(Q::new(pair(p as i128, q as i128), 8 * x * x)));
                sp = sp.add(prod);
            }
        }
        let mut s1 = Q(0, 1);
        for i in 0..n {
            s1 = s1.add(pt(i).iter().fold(Q(1, 1), |acc, &p| acc.mul(Q::new(single(p as i128), 48 * x * x))));
        }
        let nn = n as i128;
        let pow = |q: Q| (0..s).fold(Q(1, 1), |acc, _| acc.mul(q));
        let pairs = sp.mul(Q(1, nn * nn));
        let v = match method {
            Method::L2Star => pow(Q(1, 3)).add(Q(-(1 << 1), nn).mul(pow(Q(1, 2))).mul(s1)).add(pairs),
            Method::Centered => pow(Q(13, 12)).add(Q(-2, nn).mul(s1)).add(pairs),
            Method::WrapAround => pairs.add(Q(-1, 1).mul(pow(Q(4, 3)))),
            Method::Mixture => pow(Q(19, 12)).add(Q(-2, nn).mul(s1)).add(pairs),
        };
        if method == Method::L2Star {
            v.f64().sqrt()
        } else {
            v.f64()
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs() + 1e-300
    }

    fn grid_points() -> impl Strategy<Value = (usize, u32, Vec<u32>)> {
        (1usize..=4, 1u32..=5, 1usize..=40).prop_flat_map(|(s, b, n)| {
            (Just(s), Just(b), proptest::collection::vec(0u32..(1 << b), n * s))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        // Coarse grids: many ties and duplicates. Fast path and direct path against exact rationals.
        #[test]
        fn fast_and_direct_equal_exact_rationals((s, b, a) in grid_points(), mi in 0usize..4) {
            let method = METHODS[mi];
            let pts = grid_to_f64(&a, b).unwrap();
            let e = exact(&a, s, b, method);
            let fast = discrepancy(&pts, s, method).unwrap();
            let direct = discrepancy_direct(&pts, s, method).unwrap();
            prop_assert!(close(fast, e, 1e-13), "fast {fast} exact {e}");
            prop_assert!(close(direct, e, 1e-13), "direct {direct} exact {e}");
        }

        // Arbitrary floats (and sometimes repeated rows / repeated values) against the direct sum.
        #[test]
        fn fast_equals_direct_on_floats(s in 1usize..=3, n in 1usize..300, seed in any::<u64>(), dup in 0usize..3, mi in 0usize..4) {
            let method = METHODS[mi];
            let mut st = seed | 1;
            let mut next = || { st ^= st << 13; st ^= st >> 7; st ^= st << 17; (st >> 11) as f64 / (1u64 << 53) as f64 };
            let mut pts: Vec<f64> = (0..n * s).map(|_| next()).collect();
            if dup == 1 { for i in (1..n).step_by(3) { let (a, b) = pts.split_at_mut(i * s); b[..s].copy_from_slice(&a[(i - 1) * s..i * s]); } }
            if dup == 2 { for v in pts.iter_mut() { *v = (*v * 7.0).floor() / 7.0; } }
            let fast = discrepancy(&pts, s, method).unwrap();
            let direct = discrepancy_direct(&pts, s, method).unwrap();
            prop_assert!(close(fast, direct, 1e-12), "fast {fast} direct {direct}");
        }
    }

    proptest! {
        // The fixed-point conversions are exact on values of up to 105 bits (any sign, any scale).
        #[test]
        fn fixed_point_round_trips(n in 1usize..1 << 30, v in any::<i128>(), k in 0u32..100) {
            let fx = Fixed::for_n(n);
            let v = v >> (22 + k);
            prop_assert_eq!(fx.to_fixed(fx.to_dd(v)), v);
        }
    }

    #[test]
    fn larger_sets_use_every_branch() {
        // 2-D and 3-D, n above the parallel threshold, a net-like grid set: fast = direct.
        for &(s, n) in &[(2usize, 3000usize), (3, 1500)] {
            let pts: Vec<f64> = (0..n * s).map(|k| ((k as u64 * 2654435761) % 4096) as f64 / 4096.0).collect();
            for m in METHODS {
                let f = discrepancy(&pts, s, m).unwrap();
                let d = discrepancy_direct(&pts, s, m).unwrap();
                assert!(close(f, d, 1e-12), "{m:?} s={s}: fast {f} direct {d}");
            }
        }
    }

    #[test]
    fn bad_input() {
        assert!(discrepancy(&[0.5, 1.0], 2, Method::Centered).is_err());
        assert!(discrepancy(&[f64::NAN], 1, Method::Centered).is_err());
        assert!(discrepancy(&[], 1, Method::Centered).is_err());
        assert!(discrepancy(&[0.1, 0.2, 0.3], 2, Method::Centered).is_err());
        assert!(Method::from_name("XD").is_err());
        assert!(grid_to_f64(&[4], 2).is_err());
    }
}
