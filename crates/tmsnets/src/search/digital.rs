//! Local search over digitally shifted digital (0,m,2)-nets: C1 = J, C2 with t = 0 (eq. 3), and a
//! digital shift σ of the second coordinate, point i = (i, C2·i ⊕ σ).
//!
//! These are the nets a renderer generates with one XOR per point. A digital shift keeps t = 0
//! but not the toroidal distances (XOR is not a translation of the torus), so (C2, σ) together
//! is the search space. Moves: flip one entry of C2 (kept only if eq. 3 still holds) or one bit
//! of σ. A move is accepted if it does not lower (d2, −pairs at d2), or, while annealing, with
//! probability exp(−loss / T) with T falling linearly to 0. Each climb is seeded; climbs run in
//! parallel and the result does not depend on the number of threads.

use super::anneal::{chain_seed, Rng};
use crate::net::Order;
use crate::quality::is_t0_s2;
use crate::randomize::DigitalShift;
use crate::{bail, check_m, distance, mask, Result};
use rayon::prelude::*;

/// A digitally shifted digital net and how the climb that found it went.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Climb {
    pub c2: Vec<u32>,
    pub shift: u32,
    pub d2: u64,
    pub count: u64,
    /// How climb 0 started: from the paper's construction; the others from random t = 0 nets.
    pub start: &'static str,
    pub evaluations: u64,
    pub accepted: u64,
}

/// The points (i, C2·i ⊕ σ), row-major, into `out` (2^m points), by the crate's generator with
/// C1 = J and the digital shift (0, σ).
pub fn points_into(c2: &[u32], shift: u32, m: u32, out: &mut Vec<u32>) {
    out.clear();
    out.resize(2usize << m, 0);
    let j = crate::f2::anti_identity(m);
    crate::net::generate(&[&j, c2], Order::Index, &DigitalShift(vec![0, shift]), out, |v| v);
}

/// (d2, pairs at d2) of the net (C2, σ), exact.
pub fn evaluate(c2: &[u32], shift: u32, m: u32) -> Result<(u64, u64)> {
    check_m(m)?;
    crate::f2::check_matrix(c2, m)?;
    if shift >> m != 0 && m < 32 {
        bail!("the digital shift {shift} has more than m = {m} bits");
    }
    let mut pts = Vec::new();
    points_into(c2, shift, m, &mut pts);
    let r = distance::min_distance2(&pts, 2, m, true)?;
    Ok((r.d2, r.count))
}

/// A random C2 with t = 0 (C1 = J): each row uniform among those eq. (3) allows after the rows
/// above (see `conditions::random_t0`).
fn random_t0(m: u32, rng: &mut Rng) -> Vec<u32> {
    super::conditions::random_t0(m, 2, |n| rng.below(n)).remove(0)
}

fn better(a: (u64, u64), b: (u64, u64)) -> bool {
    a.0 > b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// One climb of `steps` evaluated moves from (c2, shift); `temp0` > 0 anneals (T starts at
/// temp0 · d2 of the start and falls linearly to 0). Returns the best net met.
pub fn climb_from(m: u32, c2: &[u32], shift: u32, seed: u64, steps: u64, temp0: f64) -> Result<Climb> {
    check_m(m)?;
    if !(2..=24).contains(&m) {
        bail!("the digital-net climb needs 2 ≤ m ≤ 24, got {m}");
    }
    if !is_t0_s2(c2, m) {
        bail!("the start matrix does not give a (0,{m},2)-net");
    }
    climb_with(m, c2.to_vec(), shift & mask(m), "start", Rng::new(seed), steps, temp0)
}

fn climb_with(m: u32, mut c2: Vec<u32>, mut shift: u32, start: &'static str, mut rng: Rng, steps: u64, temp0: f64) -> Result<Climb> {
    let mut pts = Vec::new();
    let mut eval = |c2: &[u32], shift: u32| -> (u64, u64) {
        points_into(c2, shift, m, &mut pts);
        let r = distance::min_distance2(&pts, 2, m, true).expect("valid net points");
        (r.d2, r.count)
    };
    let mut cur = eval(&c2, shift);
    let t_start = temp0 * cur.0 as f64;
    let mut best = Climb { c2: c2.clone(), shift, d2: cur.0, count: cur.1, start, evaluations: 1, accepted: 0 };
    let mut done = 0u64;
    while done < steps {
        // A move: one entry of C2 (column l, row k) or, with probability 1/(m+1), one bit of σ.
        let pick = rng.below((m as u64 + 1) * m as u64);
        let (col, bit) = ((pick / m as u64) as usize, (pick % m as u64) as u32);
        let (mut c2n, mut sn) = (c2.clone(), shift);
        if col == m as usize {
            sn ^= 1 << bit;
        } else {
            c2n[col] ^= 1 << bit;
            if !is_t0_s2(&c2n, m) {
                continue; // not a move of the space; not counted
            }
        }
        done += 1;
        best.evaluations += 1;
        let new = eval(&c2n, sn);
        let t = t_start * (1.0 - done as f64 / steps as f64);
        let accept = !better(cur, new)
            || (t > 0.0 && new.0 < cur.0 && rng.unit() < (-((cur.0 - new.0) as f64) / t).exp());
        if accept {
            best.accepted += 1;
            c2 = c2n;
            shift = sn;
            cur = new;
            if better(cur, (best.d2, best.count)) {
                best.c2 = c2.clone();
                best.shift = shift;
                best.d2 = cur.0;
                best.count = cur.1;
            }
        }
    }
    Ok(best)
}

/// `restarts` climbs in parallel: climb 0 from the paper's construction ('new') unshifted, the
/// others from random t = 0 nets with random shifts; climb r uses seed `chain_seed(seed, r)`.
/// The climbs are independent, so the result is the same on any number of threads.
pub fn climbs(m: u32, seed: u64, restarts: usize, steps: u64, temp0: f64) -> Result<Vec<Climb>> {
    check_m(m)?;
    if !(2..=24).contains(&m) {
        bail!("the digital-net climb needs 2 ≤ m ≤ 24, got {m}");
    }
    (0..restarts)
        .into_par_iter()
        .with_max_len(1)
        .map(|r| {
            let mut rng = Rng::new(chain_seed(seed, r));
            let (c2, shift, start) = if r == 0 {
                (crate::construct::new_construction(m)?, 0, "new")
            } else {
                (random_t0(m, &mut rng), rng.next_u64() as u32 & mask(m), "random")
            };
            climb_with(m, c2, shift, start, rng, steps, temp0)
        })
        .collect()
}

/// Every digital shift σ of one C2 (an exhaustive search of that family, in parallel): the best
/// (d2, −pairs) and the smallest σ attaining it.
pub fn best_shift(c2: &[u32], m: u32) -> Result<(u32, u64, u64)> {
    evaluate(c2, 0, m)?; // validates the input
    if m > 20 {
        bail!("all 2^m shifts of a 2^m-point net cost 4^m: m ≤ 20, got {m}");
    }
    let best = (0..1u32 << m)
        .into_par_iter()
        .map(|s| {
            let (d2, count) = evaluate(c2, s, m).expect("checked above");
            (d2, std::cmp::Reverse(count), std::cmp::Reverse(s))
        })
        .max()
        .expect("at least one shift");
    Ok((best.2 .0, best.0, best.1 .0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::min_distance2_brute;
    use crate::quality::point_set_t;
    use proptest::prelude::*;
    use super::Rng;

    /// The paper's x_j(i) definition: bit l of y is the parity of row l of C2 applied to i.
    fn slow_points(c2: &[u32], shift: u32, m: u32) -> Vec<u32> {
        let rows = crate::f2::rows(c2, m);
        let mut out = Vec::new();
        for i in 0..1u32 << m {
            let mut y = 0u32;
            for (l, &r) in rows.iter().enumerate() {
                y |= ((r & i).count_ones() & 1) << (m as usize - 1 - l);
            }
            out.extend([i, y ^ shift]);
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn points_and_d2_match_the_definitions(m in 2u32..=8, seed in any::<u64>()) {
            let mut rng = Rng::new(seed);
            let c2 = random_t0(m, &mut rng);
            prop_assert!(is_t0_s2(&c2, m));
            let shift = rng.next_u64() as u32 & mask(m);
            let mut fast = Vec::new();
            points_into(&c2, shift, m, &mut fast);
            let slow = slow_points(&c2, shift, m);
            let mut sorted_fast: Vec<[u32; 2]> = fast.chunks(2).map(|p| [p[0], p[1]]).collect();
            let mut sorted_slow: Vec<[u32; 2]> = slow.chunks(2).map(|p| [p[0], p[1]]).collect();
            sorted_fast.sort();
            sorted_slow.sort();
            prop_assert_eq!(sorted_fast, sorted_slow);
            // A digital shift keeps t = 0; the distance is exact.
            prop_assert_eq!(point_set_t(&fast, 2, m).unwrap(), 0);
            let b = min_distance2_brute(&slow, 2, m, true);
            prop_assert_eq!(evaluate(&c2, shift, m).unwrap(), (b.d2, b.count));
        }
    }

    #[test]
    fn climbs_are_deterministic_keep_t0_and_never_lose_the_start() {
        for m in [6u32, 9] {
            let a = climbs(m, 5, 3, 300, 0.02).unwrap();
            let b = climbs(m, 5, 3, 300, 0.02).unwrap();
            assert_eq!(a, b);
            let start = evaluate(&crate::construct::new_construction(m).unwrap(), 0, m).unwrap();
            assert!(a[0].d2 >= start.0, "climb 0 starts from the paper's net");
            for c in &a {
                assert!(is_t0_s2(&c.c2, m));
                assert_eq!(evaluate(&c.c2, c.shift, m).unwrap(), (c.d2, c.count));
            }
        }
    }

    #[test]
    fn best_shift_is_the_maximum_over_every_shift() {
        let m = 6;
        let c2 = crate::construct::new_construction(m).unwrap();
        let (s, d2, count) = best_shift(&c2, m).unwrap();
        let all: Vec<(u64, u64)> = (0..64).map(|s| evaluate(&c2, s, m).unwrap()).collect();
        assert_eq!(all[s as usize], (d2, count));
        assert!(all.iter().all(|&(d, c)| d < d2 || (d == d2 && c >= count)));
        // The reflection y → n−1−y is the shift by all ones: it keeps every distance.
        assert_eq!(all[63], all[0]);
    }

    #[test]
    fn bad_input() {
        assert!(evaluate(&[1, 2], 4, 2).is_err());
        assert!(climb_from(4, &[1, 2, 4, 8], 0, 1, 10, 0.0).is_err(), "C2 = J puts every point on the diagonal");
        assert!(climbs(1, 0, 1, 1, 0.0).is_err());
    }
}
