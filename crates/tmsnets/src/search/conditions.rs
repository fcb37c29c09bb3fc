//! Linear conditions on the next row of a generator matrix, shared by the row-wise matrix
//! searches (2-D in `matrix.rs`, 3-D in `matrix3.rs`).
//!
//! Row v of the next digit gives point i the digit b_i = parity(v & i). A pair (i, j) whose four
//! digit combinations (b_i, b_j) are known to cut the child or not yields, when the survivors form
//! an affine set, one or two equations v·z = r over F2.

use crate::mask;

/// A system of linear equations v·z = r over F2, kept in echelon form (pivot = top bit of z).
#[derive(Clone, Default)]
pub(crate) struct Conditions {
    z: [u32; 32],
    r: [u8; 32],
    used: u32,
}

impl Conditions {
    /// Add v·z = r; false if the system becomes inconsistent.
    #[inline]
    pub(crate) fn add(&mut self, mut z: u32, mut r: u8) -> bool {
        while z != 0 {
            let p = 31 - z.leading_zeros();
            if self.used >> p & 1 == 0 {
                self.z[p as usize] = z;
                self.r[p as usize] = r;
                self.used |= 1 << p;
                return true;
            }
            z ^= self.z[p as usize];
            r ^= self.r[p as usize];
        }
        r == 0
    }

    /// The condition of the pair (i, j) on v, from `cut`: bit 2·b_i + b_j is set when that
    /// combination of the pair's next digits makes the pair cut the child. False if no child
    /// survives (all four cut, or the system becomes inconsistent). One cutting combination alone
    /// is not affine and adds nothing (the full check of each child handles it).
    #[inline]
    pub(crate) fn add_pair(&mut self, cut: u8, i: u32, j: u32) -> bool {
        match cut {
            0 => true,
            0b1111 => false,
            // b_i = b_j cuts: need v·(i^j) = 1; b_i ≠ b_j cuts: need v·(i^j) = 0.
            0b1001 => self.add(i ^ j, 1),
            0b0110 => self.add(i ^ j, 0),
            // b_i = 0 cuts (combinations 00, 01): need v·i = 1; and so on.
            0b0011 => self.add(i, 1),
            0b1100 => self.add(i, 0),
            0b0101 => self.add(j, 1),
            0b1010 => self.add(j, 0),
            // Three combinations cut: the fourth (a, b) is forced.
            0b1110 => self.add(i, 0) && self.add(j, 0),
            0b1101 => self.add(i, 0) && self.add(j, 1),
            0b1011 => self.add(i, 1) && self.add(j, 0),
            0b0111 => self.add(i, 1) && self.add(j, 1),
            _ => true,
        }
    }

    #[inline]
    pub(crate) fn holds(&self, v: u32) -> bool {
        let mut u = self.used;
        while u != 0 {
            let p = u.trailing_zeros() as usize;
            u &= u - 1;
            if ((v & self.z[p]).count_ones() as u8 & 1) != self.r[p] {
                return false;
            }
        }
        true
    }

    pub(crate) fn rank(&self) -> u32 {
        self.used.count_ones()
    }

    /// Every v in [0, 2^m) satisfying the system, in increasing order.
    pub(crate) fn solutions(&self, m: u32) -> Vec<u32> {
        let (mut z, mut r) = (self.z, self.r);
        let mut u = self.used;
        while u != 0 {
            let p = u.trailing_zeros() as usize;
            u &= u - 1;
            let mut hi = self.used & !mask(p as u32 + 1);
            while hi != 0 {
                let q = hi.trailing_zeros() as usize;
                hi &= hi - 1;
                if z[q] >> p & 1 == 1 {
                    z[q] ^= z[p];
                    r[q] ^= r[p];
                }
            }
        }
        let mut v0 = 0u32;
        let mut u = self.used;
        while u != 0 {
            let p = u.trailing_zeros();
            u &= u - 1;
            v0 |= (r[p as usize] as u32) << p;
        }
        let free: Vec<u32> = (0..m).filter(|&f| self.used >> f & 1 == 0).collect();
        let gens: Vec<u32> = free
            .iter()
            .map(|&f| {
                let mut g = 1u32 << f;
                let mut u = self.used;
                while u != 0 {
                    let p = u.trailing_zeros();
                    u &= u - 1;
                    if z[p as usize] >> f & 1 == 1 {
                        g |= 1 << p;
                    }
                }
                g
            })
            .collect();
        let mut out: Vec<u32> = (0u32..1 << gens.len())
            .map(|s| gens.iter().enumerate().filter(|(b, _)| s >> b & 1 == 1).fold(v0, |acc, (_, &g)| acc ^ g))
            .collect();
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// `solutions`, `holds` and `add_pair` against checking every v directly.
        #[test]
        fn conditions_match_direct_checks(m in 1u32..=8, pairs in proptest::collection::vec((any::<u32>(), any::<u32>(), 0u8..16), 0..6)) {
            let mut c = Conditions::default();
            let mut consistent = true;
            for &(i, j, cut) in &pairs {
                consistent &= c.add_pair(cut, i & mask(m), j & mask(m));
                if !consistent { break; }
            }
            let parity = |v: u32, z: u32| (v & z).count_ones() & 1;
            let direct: Vec<u32> = (0..1u32 << m).filter(|&v| pairs.iter().all(|&(i, j, cut)| {
                let (bi, bj) = (parity(v, i & mask(m)), parity(v, j & mask(m)));
                let affine = !matches!(cut.count_ones(), 1);
                !affine || cut >> (2 * bi + bj) & 1 == 0
            })).collect();
            if consistent {
                prop_assert_eq!(c.solutions(m), direct.clone());
                prop_assert!((0..1u32 << m).all(|v| c.holds(v) == direct.contains(&v)));
                prop_assert_eq!(direct.len(), 1usize << (m - c.rank()), "an affine set of dimension m − rank");
            } else {
                prop_assert!(direct.is_empty());
            }
        }
    }
}
