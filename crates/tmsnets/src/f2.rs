//! Vectors and matrices over F2 = Z/2Z, packed into integers.
//!
//! A matrix is held by columns (`cols[l]`, most significant of the m bits = row 1), as in DESIGN.md.
//! Linear algebra is done on rows, which `rows` extracts: row k (0-based) has bit l set when
//! c[k][l] = 1, i.e. bit l stands for column l.

use crate::{bail, check_m, mask, Result};

/// Check that `cols` is an m×m binary matrix given by columns.
pub fn check_matrix(cols: &[u32], m: u32) -> Result<()> {
    check_m(m)?;
    if cols.len() != m as usize {
        bail!("a generator matrix for m={m} needs {m} columns, got {}", cols.len());
    }
    if let Some((l, c)) = cols.iter().enumerate().find(|(_, &c)| c & !mask(m) != 0) {
        bail!("column {l} of the matrix ({c}) does not fit in m={m} bits");
    }
    Ok(())
}

/// Row k (0-based, k = 0 is the digit of weight 1/2) as a bit vector over the columns.
pub fn rows(cols: &[u32], m: u32) -> Vec<u32> {
    (0..m)
        .map(|k| {
            let shift = m - 1 - k;
            cols.iter()
                .enumerate()
                .fold(0u32, |acc, (l, &c)| acc | (((c >> shift) & 1) << l))
        })
        .collect()
}

/// Inverse of `rows`: columns from rows.
pub fn cols_from_rows(rows: &[u32], m: u32) -> Vec<u32> {
    (0..m)
        .map(|l| {
            rows.iter()
                .enumerate()
                .fold(0u32, |acc, (k, &r)| acc | (((r >> l) & 1) << (m - 1 - k as u32)))
        })
        .collect()
}

/// A row-echelon basis indexed by pivot (highest set bit), for incremental rank tests.
#[derive(Clone, Copy, Default)]
pub struct Basis {
    by_pivot: [u32; 32],
}

impl Basis {
    /// Add `v`; returns false if `v` is a combination of the vectors already in the basis.
    #[inline]
    pub fn insert(&mut self, mut v: u32) -> bool {
        while v != 0 {
            let p = 31 - v.leading_zeros() as usize;
            if self.by_pivot[p] == 0 {
                self.by_pivot[p] = v;
                return true;
            }
            v ^= self.by_pivot[p];
        }
        false
    }
}

/// Rank over F2 of a set of bit vectors.
pub fn rank(vectors: &[u32]) -> u32 {
    let mut b = Basis::default();
    vectors.iter().filter(|&&v| b.insert(v)).count() as u32
}

/// Whether an m×m matrix (by columns) is invertible.
pub fn is_invertible(cols: &[u32], m: u32) -> bool {
    rank(cols) == m
}

/// Matrix product A·B, both by columns: column l of A·B is A applied to column l of B.
pub fn mul(a: &[u32], b: &[u32], m: u32) -> Vec<u32> {
    b.iter().map(|&col| apply(a, col, m)).collect()
}

/// A·v for a column vector v (m bits, most significant = row 1).
#[inline]
pub fn apply(a: &[u32], v: u32, m: u32) -> u32 {
    // Bit (m-1-l) of v selects column l.
    (0..m as usize)
        .filter(|&l| (v >> (m - 1 - l as u32)) & 1 == 1)
        .fold(0, |acc, l| acc ^ a[l])
}

/// Inverse of an invertible m×m matrix (by columns), or an error if it is singular.
pub fn inverse(cols: &[u32], m: u32) -> Result<Vec<u32>> {
    check_matrix(cols, m)?;
    // Gauss–Jordan on rows [A | I], rows packed as (A row bits) | (I row bits) << 32 in a u64.
    let r = rows(cols, m);
    let mut aug: Vec<u64> = r
        .iter()
        .enumerate()
        .map(|(k, &row)| row as u64 | (1u64 << (32 + k)))
        .collect();
    let n = m as usize;
    for col in 0..n {
        let Some(p) = (col..n).find(|&k| (aug[k] >> col) & 1 == 1) else {
            bail!("the matrix is singular");
        };
        aug.swap(col, p);
        for k in 0..n {
            if k != col && (aug[k] >> col) & 1 == 1 {
                aug[k] ^= aug[col];
            }
        }
    }
    // Now the left block is I, so row k of the right block is row k of A⁻¹ (over the original
    // row basis): the right block holds bits (32 + j) for column j of A⁻¹.
    let inv_rows: Vec<u32> = aug.iter().map(|&v| (v >> 32) as u32).collect();
    Ok(cols_from_rows(&inv_rows, m))
}

/// The anti-identity J (the paper's eq. 2): with C1 = J, coordinate 1 of point i is i.
pub fn anti_identity(m: u32) -> Vec<u32> {
    (0..m).map(|l| 1u32 << l).collect()
}

/// The identity matrix.
pub fn identity(m: u32) -> Vec<u32> {
    (0..m).map(|l| 1u32 << (m - 1 - l)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// c[k][l] read straight from the column convention.
    fn entry(cols: &[u32], m: u32, k: u32, l: u32) -> u32 {
        (cols[l as usize] >> (m - 1 - k)) & 1
    }

    /// Determinant over F2 by cofactor expansion (slow, obviously correct), for small m.
    fn det_slow(a: &[Vec<u32>]) -> u32 {
        let n = a.len();
        if n == 0 {
            return 1;
        }
        let mut d = 0;
        for j in 0..n {
            if a[0][j] == 1 {
                let minor: Vec<Vec<u32>> = a[1..]
                    .iter()
                    .map(|row| row.iter().enumerate().filter(|&(c, _)| c != j).map(|(_, &v)| v).collect())
                    .collect();
                d ^= det_slow(&minor);
            }
        }
        d
    }

    proptest! {
        #[test]
        fn rows_cols_roundtrip(m in 1u32..=32, seed in any::<u64>()) {
            let cols: Vec<u32> = (0..m).map(|l| (seed.rotate_left(l * 7) as u32 ^ l.wrapping_mul(0x9E37_79B9)) & mask(m)).collect();
            let r = rows(&cols, m);
            for k in 0..m { for l in 0..m {
                prop_assert_eq!((r[k as usize] >> l) & 1, entry(&cols, m, k, l));
            }}
            prop_assert_eq!(cols_from_rows(&r, m), cols);
        }

        #[test]
        fn invertible_matches_cofactor_det(m in 1u32..=6, bits in any::<u64>()) {
            let cols: Vec<u32> = (0..m).map(|l| ((bits >> (l * 6)) as u32) & mask(m)).collect();
            let a: Vec<Vec<u32>> = (0..m).map(|k| (0..m).map(|l| entry(&cols, m, k, l)).collect()).collect();
            let det = det_slow(&a);
            prop_assert_eq!(is_invertible(&cols, m), det == 1);
            match inverse(&cols, m) {
                Ok(inv) => {
                    prop_assert_eq!(det, 1);
                    prop_assert_eq!(mul(&cols, &inv, m), identity(m));
                    prop_assert_eq!(mul(&inv, &cols, m), identity(m));
                }
                Err(_) => prop_assert_eq!(det, 0),
            }
        }
    }

    #[test]
    fn j_times_j_is_identity() {
        for m in 1..=32 {
            assert_eq!(mul(&anti_identity(m), &anti_identity(m), m), identity(m));
        }
    }
}
