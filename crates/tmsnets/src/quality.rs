//! The quality parameter t: exactly for digital nets (Theorem 1 generalised, after Pirsic–Schmid),
//! the s = 2 shortcut of eq. (3), and for any point set by counting every elementary interval.

use crate::f2::{rows, Basis};
use crate::net::DigitalNet;
use crate::{bail, check_m, Result};

/// The exact t of a digital net in base 2, any s.
///
/// t = m − k*, where k* is the largest k such that for every composition d_1+…+d_s = k the first
/// d_j rows of the C_j are linearly independent (Niederreiter). Independence is monotone (a subset
/// of independent rows is independent), so k* = min over prefixes (d_1..d_{s−1}) of
/// (d_1+…+d_{s−1}) + (how many leading rows of C_s stay independent after them). The prefixes are
/// walked depth first with an incremental basis, and any prefix whose length reaches the current
/// k* is cut off: it cannot lower the minimum.
pub fn digital_t(net: &DigitalNet) -> u32 {
    let m = net.m;
    let r: Vec<Vec<u32>> = net.matrices.iter().map(|c| rows(c, m)).collect();
    let mut kstar = m;
    walk(&r, 0, 0, Basis::default(), &mut kstar);
    m - kstar
}

fn walk(r: &[Vec<u32>], dim: usize, used: u32, basis: Basis, kstar: &mut u32) {
    if dim + 1 == r.len() {
        // Last dimension: take its rows until one depends on the others.
        let mut b = basis;
        let mut d = 0;
        while used + d < *kstar && b.insert(r[dim][d as usize]) {
            d += 1;
        }
        *kstar = (*kstar).min(used + d);
        return;
    }
    let mut b = basis;
    let mut d = 0u32;
    loop {
        if used + d >= *kstar {
            return;
        }
        walk(r, dim + 1, used + d, b, kstar);
        if used + d >= *kstar || d as usize == r[dim].len() {
            return;
        }
        if !b.insert(r[dim][d as usize]) {
            // d+1 rows of this dimension (with the prefix) are dependent: k* ≤ used + d.
            *kstar = (*kstar).min(used + d);
            return;
        }
        d += 1;
    }
}

/// Theorem 1 in full: whether the net is a (0,m,s)-net.
pub fn is_t0(net: &DigitalNet) -> bool {
    digital_t(net) == 0
}

/// The s = 2 shortcut of eq. (3): with C1 = J, C1, C2 generate a (0,m,2)-net iff every leading
/// principal minor S_k of C2 (k = 1..m) is non-singular.
pub fn is_t0_s2(c2: &[u32], m: u32) -> bool {
    let r = rows(c2, m);
    (1..=m).all(|k| {
        let mask = crate::mask(k);
        let mut b = Basis::default();
        r[..k as usize].iter().all(|&row| b.insert(row & mask))
    })
}

/// The t of any point set of 2^m integer points on the 2^m grid in s dimensions (row-major),
/// by counting the points in every elementary interval: the smallest t such that every
/// elementary interval of volume 2^(t−m) holds exactly 2^t points.
pub fn point_set_t(points: &[u32], s: usize, m: u32) -> Result<u32> {
    check_m(m)?;
    if s == 0 || !points.len().is_multiple_of(s) {
        bail!("points must be a whole number of {s}-dimensional rows");
    }
    let n = points.len() / s;
    if m > 30 || n != 1usize << m {
        bail!("the elementary-interval test needs 2^m points for m ≤ 30: got {n} points for m={m}");
    }
    if let Some(&v) = points.iter().find(|&&v| (v as u64) >> m != 0) {
        bail!("coordinate {v} is off the 2^{m} grid");
    }
    // A (t,m,s)-net is also a (t+1,m,s)-net, so the first t that passes is the answer.
    for t in 0..=m {
        if every_interval_holds(points, s, m, m - t) {
            return Ok(t);
        }
    }
    unreachable!("t = m always holds for 2^m points")
}

/// Whether every elementary interval of volume 2^-k (every composition d of k into s parts)
/// holds exactly 2^(m−k) points.
pub fn every_interval_holds(points: &[u32], s: usize, m: u32, k: u32) -> bool {
    let want = 1u32 << (m - k);
    let mut counts = vec![0u32; 1usize << k];
    compositions(k, s).iter().all(|d| {
        counts.iter_mut().for_each(|c| *c = 0);
        for p in points.chunks_exact(s) {
            counts[cell_index(p, d, m)] += 1;
        }
        counts.iter().all(|&c| c == want)
    })
}

/// The elementary interval of shape d (d_j leading digits of coordinate j) holding point p.
#[inline]
pub fn cell_index(p: &[u32], d: &[u32], m: u32) -> usize {
    let mut idx = 0usize;
    for (&x, &dj) in p.iter().zip(d) {
        if dj > 0 {
            idx = (idx << dj) | (x >> (m - dj)) as usize;
        }
    }
    idx
}

/// All compositions of k into s non-negative parts.
pub fn compositions(k: u32, s: usize) -> Vec<Vec<u32>> {
    if s == 1 {
        return vec![vec![k]];
    }
    (0..=k)
        .flat_map(|d| {
            compositions(k - d, s - 1).into_iter().map(move |mut rest| {
                rest.insert(0, d);
                rest
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::f2::{anti_identity, rank};
    use proptest::prelude::*;

    /// Niederreiter's definition checked literally: every composition, full rank of the stacked rows.
    fn digital_t_slow(net: &DigitalNet) -> u32 {
        let m = net.m;
        let r: Vec<Vec<u32>> = net.matrices.iter().map(|c| rows(c, m)).collect();
        let ok = |k: u32| {
            compositions(k, net.s()).iter().all(|d| {
                let stacked: Vec<u32> =
                    d.iter().zip(&r).flat_map(|(&dj, rj)| rj[..dj as usize].to_vec()).collect();
                rank(&stacked) == k
            })
        };
        let kstar = (0..=m).rev().find(|&k| ok(k)).unwrap();
        m - kstar
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn digital_t_matches_definition_and_counting(m in 1u32..=9, s in 1usize..=4, seed in any::<u64>(), sparse in any::<bool>()) {
            let mut rng = crate::bits::SplitMix64(seed);
            let mut rnd = || rng.next_u32();
            let mats: Vec<Vec<u32>> = (0..s).map(|j| {
                if j == 0 && sparse { anti_identity(m) } else {
                    (0..m).map(|_| rnd() & crate::mask(m)).collect()
                }
            }).collect();
            let net = DigitalNet::new(m, mats).unwrap();
            let t = digital_t(&net);
            prop_assert_eq!(t, digital_t_slow(&net));
            prop_assert_eq!(t, point_set_t(&net.points(), s, m).unwrap());
            if s == 2 && sparse {
                prop_assert_eq!(is_t0_s2(&net.matrices[1], m), t == 0);
            }
        }

        /// Both branches on purpose (a random C2 has t = 0 with probability 2^-m only): a t = 0
        /// C2 from a known family (LP or the paper's construction) under random row operations
        /// "row k += rows above", which keep every leading minor non-singular; or the same with
        /// one row k made dependent on the rows above within its first k+1 entries (S_(k+1)
        /// singular, so t > 0).
        #[test]
        fn s2_shortcut_matches_theorem1(m in 1u32..=12, seed in any::<u64>(), broken in any::<bool>()) {
            let mut rng = crate::bits::SplitMix64(seed);
            let mut rnd = || rng.next_u32();
            let base = if seed & 1 == 0 {
                crate::construct::larcher_pillichshammer(m)
            } else {
                crate::construct::new_construction(m).unwrap()
            };
            let mut r = rows(&base, m);
            for k in 1..m as usize {
                for l in 0..k {
                    if rnd() & 1 == 1 {
                        r[k] ^= r[l];
                    }
                }
            }
            if broken {
                let k = (rnd() % m) as usize;
                let combo = (0..k).filter(|_| rnd() & 1 == 1).fold(0u32, |acc, l| acc ^ r[l]);
                let lead = crate::mask(k as u32 + 1);
                r[k] = (combo & lead) | (rnd() & crate::mask(m) & !lead);
            }
            let c2 = crate::f2::cols_from_rows(&r, m);
            let net = DigitalNet::new(m, vec![anti_identity(m), c2.clone()]).unwrap();
            prop_assert_eq!(is_t0_s2(&c2, m), !broken);
            prop_assert_eq!(is_t0(&net), !broken);
            prop_assert_eq!(point_set_t(&net.points(), 2, m).unwrap() == 0, !broken);
        }
    }

    #[test]
    fn point_set_t_rejects_bad_input() {
        assert!(point_set_t(&[0, 1, 2], 2, 1).is_err());
        assert!(point_set_t(&[0, 0, 1, 2], 2, 1).is_err());
        assert!(point_set_t(&[0, 0, 1, 1], 2, 1).is_ok());
    }

    #[test]
    fn duplicated_points_have_t_m() {
        let pts = vec![0u32; 2 * 16];
        assert_eq!(point_set_t(&pts, 2, 4).unwrap(), 4);
    }
}
