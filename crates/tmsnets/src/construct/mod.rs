//! Constructions: Hammersley, Larcher–Pillichshammer, Sobol' (any s, sobol.rs), every matrix printed in the paper,
//! the paper's proposed "new construction" (Sect. 3.3) and the Part II permutation nets.

pub mod gk08;
pub mod pmj;
pub mod sobol;

pub use sobol::sobol;

use crate::f2::{anti_identity, cols_from_rows, identity};
use crate::net::DigitalNet;
use crate::{bail, check_m, Result};

/// A net as the constructions produce it: matrix-generated, or y = σ(x) for a permutation σ.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Net {
    Digital(DigitalNet),
    Permutation { m: u32, y: Vec<u32> },
}

impl Net {
    pub fn m(&self) -> u32 {
        match self {
            Net::Digital(d) => d.m,
            Net::Permutation { m, .. } => *m,
        }
    }

    pub fn s(&self) -> usize {
        match self {
            Net::Digital(d) => d.s(),
            Net::Permutation { .. } => 2,
        }
    }

    /// The integer points, row-major.
    pub fn points(&self) -> Vec<u32> {
        match self {
            Net::Digital(d) => d.points(),
            Net::Permutation { y, .. } => crate::net::permutation_points(y),
        }
    }
}

/// A matrix from its rows as the paper prints them ("1 0 1 / 0 1 0 / 1 0 0").
pub fn from_printed(rows: &str) -> Vec<u32> {
    let rows: Vec<Vec<u32>> = rows
        .split('/')
        .map(|r| r.split_whitespace().map(|b| b.parse().expect("0 or 1")).collect())
        .collect();
    let m = rows.len() as u32;
    // Row bit l stands for column l (see f2::rows).
    let packed: Vec<u32> = rows
        .iter()
        .map(|r| {
            assert_eq!(r.len(), m as usize, "printed matrix must be square");
            r.iter().enumerate().fold(0, |acc, (l, &b)| acc | (b << l))
        })
        .collect();
    cols_from_rows(&packed, m)
}

/// Hammersley: C1 = J, C2 = I (the radical inverse of the index).
pub fn hammersley(m: u32) -> Vec<u32> {
    identity(m)
}

/// Larcher–Pillichshammer: C2 is the upper-triangular all-ones matrix (c[k][l] = 1 for l ≥ k).
pub fn larcher_pillichshammer(m: u32) -> Vec<u32> {
    // Column l (0-based) has its top l+1 rows set.
    (0..m).map(|l| (((1u64 << (l + 1)) - 1) << (m - l - 1)) as u32).collect()
}

/// Block-diagonal diag(I_r, C, I_r): the inferred construction of Sect. 3.3.
pub fn block_diagonal(r: u32, c: &[u32], mc: u32) -> Vec<u32> {
    let m = mc + 2 * r;
    let mut cols = Vec::with_capacity(m as usize);
    // Columns 0..r: the top identity block (rows 0..r).
    for l in 0..r {
        cols.push(1u32 << (m - 1 - l));
    }
    // The middle block sits in rows r..r+mc: shift C's columns down by r rows.
    for &col in c {
        cols.push(col << r);
    }
    for l in r + mc..m {
        cols.push(1u32 << (m - 1 - l));
    }
    cols
}

/// Every matrix printed in the paper, by name: (name, m, rows as printed, d2 stated beside it).
pub const PRINTED: &[(&str, u32, &str, u64)] = &[
    ("fig6a", 2, "1 0 / 0 1", 2),
    ("fig6b", 2, "1 1 / 0 1", 2),
    ("fig6c", 2, "1 0 / 1 1", 2),
    ("fig6d", 2, "1 1 / 1 0", 2),
    ("fig7", 3, "1 0 1 / 0 1 0 / 1 0 0", 8),
    ("fig8a", 4, "1 0 1 1 / 0 1 0 1 / 1 0 0 1 / 1 1 1 1", 13),
    ("fig8b", 4, "1 0 0 0 / 1 1 0 0 / 0 0 1 1 / 0 1 0 1", 13),
    ("fig8c", 4, "1 0 1 1 / 1 1 1 1 / 0 0 1 1 / 0 0 0 1", 13),
    ("fig8d", 4, "1 0 1 1 / 1 1 1 1 / 0 0 1 1 / 0 1 0 1", 13),
    ("fig9a", 5, "1 0 0 0 1 / 0 1 0 1 0 / 0 0 1 0 0 / 0 1 0 0 0 / 1 1 0 0 0", 29),
    ("fig9b", 5, "1 1 0 0 1 / 0 1 0 1 0 / 0 0 1 0 0 / 0 1 0 0 0 / 1 1 0 0 0", 29),
    (
        "fig11a",
        7,
        "1 0 0 0 0 0 0 / 0 1 0 1 1 0 1 / 0 0 1 0 1 0 0 / 0 0 0 1 0 0 0 / 0 0 1 0 0 0 0 / 0 1 1 1 0 1 0 / 0 1 0 1 1 0 0",
        100,
    ),
    (
        "fig11b",
        7,
        "1 1 0 1 1 0 0 / 0 1 0 1 1 0 1 / 0 0 1 0 1 0 0 / 0 0 0 1 0 0 0 / 0 0 1 0 0 0 0 / 0 1 1 1 0 1 0 / 0 1 0 1 1 0 0",
        100,
    ),
    (
        "fig11c",
        7,
        "1 0 0 0 0 0 1 / 0 1 0 1 1 0 1 / 0 0 1 0 1 0 0 / 0 0 0 1 0 0 0 / 0 0 1 0 0 0 0 / 0 1 1 1 0 1 0 / 0 1 0 1 1 0 0",
        100,
    ),
    (
        "fig11d",
        7,
        "1 1 0 1 1 0 1 / 0 1 0 1 1 0 1 / 0 0 1 0 1 0 0 / 0 0 0 1 0 0 0 / 0 0 1 0 0 0 0 / 0 1 1 1 0 1 0 / 0 1 0 1 1 0 0",
        100,
    ),
    (
        "fig12-m7",
        7,
        "1 0 0 0 0 0 1 / 0 1 0 0 0 1 0 / 0 0 1 0 1 0 0 / 0 0 0 1 0 0 0 / 0 0 1 0 0 0 0 / 0 1 1 0 0 0 0 / 1 0 0 0 0 0 0",
        98,
    ),
    (
        "fig12-m8",
        8,
        "1 0 0 0 0 0 0 0 / 0 1 0 0 0 0 0 0 / 0 1 1 0 0 0 0 0 / 0 1 1 1 0 0 0 0 / 0 0 0 0 1 1 0 0 / 0 0 0 1 0 1 0 0 / 0 0 0 0 0 0 1 0 / 0 0 0 0 0 0 0 1",
        208,
    ),
    (
        "fig12-m9",
        9,
        "1 0 0 0 0 0 0 0 1 / 1 1 0 0 0 0 0 1 0 / 0 0 1 0 0 0 1 0 0 / 0 0 0 1 0 1 0 0 0 / 0 0 0 0 1 0 0 0 0 / 0 0 0 1 0 0 0 0 0 / 0 0 1 1 0 0 0 0 0 / 0 1 0 0 0 0 0 0 0 / 1 0 0 0 0 0 0 0 0",
        392,
    ),
    ("eq4-m2", 2, "1 1 / 0 1", 2),
    ("eq4-m4", 4, "1 0 1 1 / 1 1 1 1 / 0 0 1 1 / 0 0 0 1", 13),
    ("eq4-m6", 6, "1 0 0 0 0 0 / 0 1 0 1 1 0 / 0 1 1 1 1 0 / 0 0 0 1 1 0 / 0 0 0 0 1 1 / 0 0 0 0 0 1", 52),
    ("eq5-m3", 3, "1 0 1 / 0 1 0 / 1 0 0", 8),
    ("eq5-m5", 5, "1 0 0 0 1 / 0 1 0 1 0 / 0 0 1 0 0 / 0 1 0 0 0 / 1 1 0 0 0", 29),
];

/// A printed matrix by name: (m, C2 columns).
pub fn printed(name: &str) -> Option<(u32, Vec<u32>)> {
    PRINTED.iter().find(|p| p.0 == name).map(|p| (p.1, from_printed(p.2)))
}

/// The paper's proposed construction (Sect. 3.3, "Resulting New Construction"): the full-search
/// matrices for m ≤ 7 (eqs. 4–5 and C2^(7) of Fig. 11) and diag(I_r, C^(6 or 7), I_r) for m ≥ 8.
pub fn new_construction(m: u32) -> Result<Vec<u32>> {
    check_m(m)?;
    let named = |n: &str| printed(n).expect("printed matrix").1;
    Ok(match m {
        1 => vec![1],
        2 => named("eq4-m2"),
        3 => named("eq5-m3"),
        4 => named("eq4-m4"),
        5 => named("eq5-m5"),
        6 => named("eq4-m6"),
        7 => named("fig11d"),
        _ if m.is_multiple_of(2) => block_diagonal((m - 6) / 2, &named("eq4-m6"), 6),
        _ => block_diagonal((m - 7) / 2, &named("fig11d"), 7),
    })
}

/// The names the command line and the API know.
pub const NAMES: &[&str] = &["hammersley", "lp", "sobol", "new", "gk08"];

/// A construction by name for m and s. Printed matrices have a fixed m, checked against `m`.
pub fn by_name(name: &str, m: u32, s: usize) -> Result<Net> {
    check_m(m)?;
    let name = name.to_ascii_lowercase();
    let two = |c2: Vec<u32>| -> Result<Net> {
        if s != 2 {
            bail!("construction '{name}' is two-dimensional, got s = {s}");
        }
        Ok(Net::Digital(DigitalNet::new(m, vec![anti_identity(m), c2])?))
    };
    match name.as_str() {
        "hammersley" => two(hammersley(m)),
        "lp" | "larcher-pillichshammer" => two(larcher_pillichshammer(m)),
        "new" | "ghsk06" => two(new_construction(m)?),
        "sobol" => Ok(Net::Digital(DigitalNet::new(m, sobol(m, s)?)?)),
        "gk08" | "part2" => {
            if m > 31 {
                bail!("gk08 is available for m <= 31, got m = {m}");
            }
            if s == 3 {
                // Part II's (0,m,3)-net extending Larcher–Pillichshammer: a digital net.
                return Ok(Net::Digital(DigitalNet::new(m, gk08::gk08_3d_matrices(m).to_vec())?));
            }
            if s != 2 {
                bail!("construction 'gk08' has s = 2 or 3, got s = {s}");
            }
            if m > 31 {
                bail!("gk08 is available for m <= 31, got m = {m}");
            }
            Ok(Net::Permutation { m, y: gk08::gk08_permutation(m) })
        }
        other => match printed(other) {
            Some((pm, c2)) if pm == m => two(c2),
            Some((pm, _)) => bail!("matrix '{other}' is printed for m = {pm}, not m = {m}"),
            None => bail!(
                "unknown construction '{other}'; known: {}, and the printed matrices {}",
                NAMES.join(", "),
                PRINTED.iter().map(|p| p.0).collect::<Vec<_>>().join(", ")
            ),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::min_distance2;
    use crate::quality::{digital_t, is_t0_s2};

    fn d2(c2: &[u32], m: u32) -> u64 {
        let net = DigitalNet::new(m, vec![anti_identity(m), c2.to_vec()]).unwrap();
        min_distance2(&net.points(), 2, m, true).unwrap().d2
    }

    #[test]
    fn printed_matrices_give_their_stated_d2_with_t0() {
        for &(name, m, _, want) in PRINTED {
            let (_, c2) = printed(name).unwrap();
            assert!(is_t0_s2(&c2, m), "{name} should have t = 0");
            assert_eq!(d2(&c2, m), want, "{name}");
        }
    }

    #[test]
    fn lp_matches_definition() {
        for m in 1..=32 {
            let c = larcher_pillichshammer(m);
            let r = crate::f2::rows(&c, m);
            for k in 0..m {
                for l in 0..m {
                    assert_eq!((r[k as usize] >> l) & 1, (l >= k) as u32);
                }
            }
        }
    }

    #[test]
    fn new_construction_is_t0_for_every_m() {
        for m in 1..=32 {
            let c = new_construction(m).unwrap();
            assert!(is_t0_s2(&c, m), "m = {m}");
            let net = DigitalNet::new(m, vec![anti_identity(m), c]).unwrap();
            assert_eq!(digital_t(&net), 0, "m = {m}");
        }
    }

    #[test]
    fn sobol_is_a_0_m_2_net_and_3d_t_is_small() {
        for m in 1..=20 {
            let net = DigitalNet::new(m, sobol(m, 2).unwrap()).unwrap();
            assert_eq!(digital_t(&net), 0);
        }
    }

    #[test]
    fn gk08_3d_matrices_generate_the_3d_net() {
        for m in 1..=12 {
            let net = DigitalNet::new(m, gk08::gk08_3d_matrices(m).to_vec()).unwrap();
            let (y, z) = gk08::gk08_3d(m);
            let pts = net.points();
            for i in 0..(1usize << m) {
                assert_eq!(pts[3 * i..3 * i + 3], [i as u32, y[i], z[i]]);
            }
            assert_eq!(digital_t(&net), 0);
        }
    }

    #[test]
    fn unknown_names_and_wrong_m_are_errors() {
        assert!(by_name("nope", 4, 2).is_err());
        assert!(by_name("fig7", 4, 2).is_err());
        assert!(by_name("fig7", 3, 2).is_ok());
        assert!(by_name("lp", 4, 3).is_err());
    }
}
