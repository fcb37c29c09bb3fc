//! The machinery every annealer shares (`anneal`, `flip`, and in part `sequence`).
//!
//! The parameters and the temperature schedule, the pair penalty, the Metropolis test, the set of
//! points in conflict, the test of an involutive move, and the running of independent seeded chains
//! with the best over them (`sequence` uses the schedule, the Metropolis test and the conflict set).

use crate::bits::Rng;
use crate::{bail, Result};
use rayon::prelude::*;

/// The weight of a pair closer than the target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Penalty {
    /// Every pair below the target counts 1.
    Count,
    /// A pair at d² < D counts D − d².
    Linear,
    /// A pair at d² < D counts (D − d²)² / D (rounded up, so at least 1).
    Quadratic,
}

impl Penalty {
    /// The penalty named `count`, `linear` or `quadratic`.
    pub fn parse(name: &str) -> Result<Penalty> {
        match name {
            "count" => Ok(Penalty::Count),
            "linear" => Ok(Penalty::Linear),
            "quadratic" => Ok(Penalty::Quadratic),
            other => bail!("penalty must be count, linear or quadratic, got '{other}'"),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Penalty::Count => "count",
            Penalty::Linear => "linear",
            Penalty::Quadratic => "quadratic",
        }
    }

    /// The weight of a pair at d² < target.
    #[inline]
    pub fn weight(self, target: u64, d2: u64) -> i64 {
        match self {
            Penalty::Count => 1,
            Penalty::Linear => (target - d2) as i64,
            Penalty::Quadratic => {
                let g = target - d2;
                (g * g).div_ceil(target) as i64
            }
        }
    }

    /// A temperature `t` of the schedule in energy units: in pairs for `Count`, else as a fraction
    /// of the target.
    #[inline]
    pub fn scale(self, t: f64, target: u64) -> f64 {
        match self {
            Penalty::Count => t,
            Penalty::Linear | Penalty::Quadratic => t * target as f64,
        }
    }
}

/// The temperature cycle and the aim of the moves, the same for every annealer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    /// Temperature at the start / end of every cycle (geometric in between), in the annealer's
    /// units (see `Penalty::scale`; the sequence optimiser's weight scale).
    pub t_hi: f64,
    pub t_lo: f64,
    /// Moves per temperature cycle.
    pub cycle: u64,
    /// Probability that a move starts from a point in conflict (else a uniformly random point).
    pub focus: f64,
}

impl Schedule {
    pub fn check(&self) -> Result<()> {
        if !(self.t_hi >= 0.0 && self.t_lo >= 0.0 && self.cycle > 0 && (0.0..=1.0).contains(&self.focus)) {
            bail!("temperatures must be ≥ 0, cycle > 0 and focus in [0, 1]");
        }
        Ok(())
    }

    /// The temperature at `phase` of the cycle, geometric from t_hi to t_lo (0 when t_hi is).
    #[inline]
    pub fn at(&self, phase: u64) -> f64 {
        if self.t_hi == 0.0 {
            return 0.0;
        }
        let f = phase as f64 / self.cycle.max(1) as f64;
        self.t_hi * (self.t_lo / self.t_hi).powf(f)
    }
}

/// The parameters of a net annealer (per chain): what both share, and `moves`, those of its own
/// moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Params<M> {
    pub penalty: Penalty,
    pub schedule: Schedule,
    /// After a cycle without a new best, go back to the chain's best net with this probability.
    pub restore: f64,
    pub moves: M,
}

impl<M> Params<M> {
    /// The quadratic penalty and no restore, with `schedule` and `moves`.
    pub fn new(schedule: Schedule, moves: M) -> Params<M> {
        Params { penalty: Penalty::Quadratic, schedule, restore: 0.0, moves }
    }

    /// The same with `cycle` moves per temperature cycle.
    pub fn with_cycle(self, cycle: u64) -> Params<M> {
        Params { schedule: Schedule { cycle, ..self.schedule }, ..self }
    }

    /// Errors unless the schedule is valid and restore in [0, 1] (the moves' own are checked by
    /// their annealer).
    pub fn check(&self) -> Result<()> {
        self.schedule.check()?;
        if !(0.0..=1.0).contains(&self.restore) {
            bail!("restore must be in [0, 1]");
        }
        Ok(())
    }
}

/// The Metropolis test: accept a change `delta` of the energy at temperature `temp` (one draw
/// only when delta > 0 and temp > 0).
#[inline]
pub fn metropolis(delta: i64, temp: f64, rng: &mut Rng) -> bool {
    delta <= 0 || (temp > 0.0 && rng.unit() < (-(delta as f64) / temp).exp())
}

/// Per point the number of neighbours closer than the target (`cc`), and the points with cc > 0
/// in a list with O(1) insert and remove (so that moves can be aimed at them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Conflicts {
    pub cc: Vec<u32>,
    pub bad: Vec<u32>,
    /// Each point's position in `bad` (u32::MAX if absent).
    bad_pos: Vec<u32>,
}

impl Conflicts {
    pub fn new(n: usize) -> Conflicts {
        Conflicts { cc: vec![0; n], bad: Vec::new(), bad_pos: vec![u32::MAX; n] }
    }

    /// Empty the list (the counts are left to the caller).
    pub fn clear(&mut self) {
        self.bad.clear();
        self.bad_pos.iter_mut().for_each(|p| *p = u32::MAX);
    }

    pub fn insert(&mut self, x: u32) {
        if self.bad_pos[x as usize] == u32::MAX {
            self.bad_pos[x as usize] = self.bad.len() as u32;
            self.bad.push(x);
        }
    }

    fn remove(&mut self, x: u32) {
        let p = self.bad_pos[x as usize];
        if p != u32::MAX {
            let last = self.bad.pop().unwrap();
            if last != x {
                self.bad[p as usize] = last;
                self.bad_pos[last as usize] = p;
            }
            self.bad_pos[x as usize] = u32::MAX;
        }
    }

    /// Bring z's membership of the list in line with its count.
    pub fn touch(&mut self, z: u32) {
        if self.cc[z as usize] > 0 {
            self.insert(z)
        } else {
            self.remove(z)
        }
    }

    /// An accepted move replaced the close pairs `before` by `after`.
    pub fn replace_pairs(&mut self, before: &[(u32, u32)], after: &[(u32, u32)]) {
        for &(a, b) in before {
            self.cc[a as usize] -= 1;
            self.cc[b as usize] -= 1;
        }
        for &(a, b) in after {
            self.cc[a as usize] += 1;
            self.cc[b as usize] += 1;
        }
        for &(a, b) in before.iter().chain(after) {
            self.touch(a);
            self.touch(b);
        }
    }
}

/// Where a chain is in its temperature cycle.
#[derive(Clone, Debug, Default)]
pub struct Cycle {
    pub phase: u64,
    /// The temperature, refreshed every 256 moves.
    pub temp: f64,
    pub improved: bool,
}

impl Cycle {
    /// Whether the temperature is due for a refresh (every 256 moves).
    #[inline]
    pub fn due(&self) -> bool {
        self.phase & 255 == 0
    }

    /// Count one move; true when the cycle of `cycle` moves is over (the phase restarts at 0).
    #[inline]
    pub fn tick(&mut self, cycle: u64) -> bool {
        self.phase += 1;
        if self.phase >= cycle {
            self.phase = 0;
            true
        } else {
            false
        }
    }
}

/// What both net chains keep beside their net: the parameters, the target and the energy, the
/// conflict set, the generator, the counters, the cycle and the best (d2, pairs at it).
#[derive(Clone, Debug)]
pub struct Core<M> {
    pub params: Params<M>,
    /// Target D: pairs at d² < D are penalised.
    pub target: u64,
    /// ⌊√(D − 1)⌋: no penalised pair differs by more along any axis.
    pub reach: u64,
    pub energy: i64,
    pub conf: Conflicts,
    pub rng: Rng,
    /// Moves made and accepted.
    pub moves: u64,
    pub accepted: u64,
    pub cycle: Cycle,
    pub best_d2: u64,
    pub best_count: u64,
    /// Scratch for `try_involution`: the close pairs before and after the move.
    pub before: Vec<(u32, u32)>,
    pub after: Vec<(u32, u32)>,
}

impl<M> Core<M> {
    /// The state of a chain of n points seeded with `seed`, whose start net has (d2, count).
    pub fn new(n: usize, seed: u64, params: Params<M>, d2: u64, count: u64) -> Core<M> {
        Core {
            params,
            target: 0,
            reach: 0,
            energy: 0,
            conf: Conflicts::new(n),
            rng: Rng::new(seed),
            moves: 0,
            accepted: 0,
            cycle: Cycle::default(),
            best_d2: d2,
            best_count: count,
            before: Vec::with_capacity(256),
            after: Vec::with_capacity(256),
        }
    }

    /// The current temperature in energy units.
    pub fn temperature(&self) -> f64 {
        self.params.penalty.scale(self.params.schedule.at(self.cycle.phase), self.target)
    }

    /// The weight of a pair at d² < target.
    #[inline]
    pub fn weight(&self, d2: u64) -> i64 {
        self.params.penalty.weight(self.target, d2)
    }

    /// Offer the measured net at E = 0 (d2 ≥ target): whether it beats the best (larger d2, then
    /// fewer pairs at it), which it then becomes.
    pub fn offer(&mut self, md: crate::distance::MinDist) -> bool {
        debug_assert!(md.d2 >= self.target);
        if !better(md.d2, md.count, self.best_d2, self.best_count) {
            return false;
        }
        self.best_d2 = md.d2;
        self.best_count = md.count;
        self.cycle.improved = true;
        true
    }

    /// At the end of a cycle without a new best: whether to go back to the best net (with
    /// probability `restore`; one draw only if restore > 0).
    pub fn restore_due(&mut self) -> bool {
        !self.cycle.improved && self.params.restore > 0.0 && self.rng.unit() < self.params.restore
    }

    /// Refresh the temperature if due and pick the point of n a move starts from: a point in
    /// conflict with probability `focus`, else any point.
    pub fn propose(&mut self, n: u32) -> u32 {
        if self.cycle.due() {
            self.cycle.temp = self.temperature();
        }
        if !self.conf.bad.is_empty() && self.rng.unit() < self.params.schedule.focus {
            self.conf.bad[self.rng.below(self.conf.bad.len() as u64) as usize]
        } else {
            self.rng.below(n as u64) as u32
        }
    }
}

/// Make or refuse an involutive move (one that undoes itself) of `chain` by the Metropolis test.
/// `pairs` sums the weights of the close pairs the move touches, pushing them; it is evaluated
/// before and after `apply`. An accepted move updates the energy and the conflict set; a refused
/// one is undone by applying it again. Returns whether it was accepted.
pub(crate) fn try_involution<C, M>(
    chain: &mut C,
    core: impl Fn(&mut C) -> &mut Core<M>,
    pairs: impl Fn(&C, &mut Vec<(u32, u32)>) -> i64,
    mut apply: impl FnMut(&mut C),
) -> bool {
    let k = core(chain);
    let (mut before, mut after) = (std::mem::take(&mut k.before), std::mem::take(&mut k.after));
    before.clear();
    after.clear();
    let e0 = pairs(chain, &mut before);
    apply(chain);
    let e1 = pairs(chain, &mut after);
    let delta = e1 - e0;
    let k = core(chain);
    let accept = metropolis(delta, k.cycle.temp, &mut k.rng);
    if accept {
        k.accepted += 1;
        k.energy += delta;
        k.conf.replace_pairs(&before, &after);
    }
    k.before = before;
    k.after = after;
    if !accept {
        apply(chain);
    }
    accept
}

/// Whether (d2, count) beats (best_d2, best_count): larger d2, then fewer pairs at it.
#[inline]
pub fn better(d2: u64, count: u64, best_d2: u64, best_count: u64) -> bool {
    d2 > best_d2 || (d2 == best_d2 && count < best_count)
}

/// The seed of chain `index` of a run seeded with `seed`.
pub fn chain_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17)
}

/// Where a chain stands: moves made and accepted, the target, the energy, the points in conflict,
/// the temperature, and its best (d2, pairs at d2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    pub moves: u64,
    pub accepted: u64,
    pub target: u64,
    pub energy: i64,
    pub conflicted: usize,
    pub temperature: f64,
    pub best_d2: u64,
    pub best_count: u64,
}

/// One annealing chain, as the runner of several sees it (implemented by `anneal_chain!`).
pub trait AnnealChain: Clone + Send {
    /// Replace the chain's generator.
    fn reseed(&mut self, rng: Rng);
    /// Make `moves` proposed moves.
    fn run(&mut self, moves: u64);
    fn status(&self) -> Status;
    /// The chain's best net (y, or the points row-major).
    fn best_net(&self) -> &[u32];
}

/// `AnnealChain` for a chain type with a field `core` (a `Core`), the method step (one proposed
/// move), and the best net in field `$best`.
macro_rules! anneal_chain {
    ($chain:ty, $best:ident) => {
        impl $crate::search::annealing::AnnealChain for $chain {
            fn reseed(&mut self, rng: $crate::bits::Rng) {
                self.core.rng = rng;
            }

            fn run(&mut self, moves: u64) {
                for _ in 0..moves {
                    <$chain>::step(self);
                }
            }

            fn status(&self) -> $crate::search::annealing::Status {
                $crate::search::annealing::Status {
                    moves: self.core.moves,
                    accepted: self.core.accepted,
                    target: self.core.target,
                    energy: self.core.energy,
                    conflicted: self.core.conf.bad.len(),
                    temperature: self.core.temperature(),
                    best_d2: self.core.best_d2,
                    best_count: self.core.best_count,
                }
            }

            fn best_net(&self) -> &[u32] {
                &self.$best
            }
        }
    };
}
pub(crate) use anneal_chain;

/// Independent chains from one start net; the best over chains.
#[derive(Clone, Debug)]
pub struct Annealer<C> {
    pub seed: u64,
    pub chains: Vec<C>,
}

/// The best net of a run: d2, pairs at d2, the net (y, or the points row-major) and the chain
/// that found it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Best {
    pub d2: u64,
    pub count: u64,
    pub net: Vec<u32>,
    pub chain: usize,
}

impl<C: AnnealChain> Annealer<C> {
    /// `chains` copies of the chain `make(chain_seed(seed, 0))`, copy k reseeded with
    /// chain_seed(seed, k).
    pub fn spawn(chains: usize, seed: u64, make: impl FnOnce(u64) -> Result<C>) -> Result<Annealer<C>> {
        if chains == 0 {
            bail!("annealing needs at least one chain");
        }
        let first = make(chain_seed(seed, 0))?;
        let mut all = vec![first.clone()];
        for k in 1..chains {
            let mut ch = first.clone();
            ch.reseed(Rng::new(chain_seed(seed, k)));
            all.push(ch);
        }
        Ok(Annealer { seed, chains: all })
    }

    /// Every chain makes `moves` more moves (in parallel; the chains never interact).
    pub fn run(&mut self, moves: u64) {
        self.chains.par_iter_mut().for_each(|c| c.run(moves));
    }

    /// Largest d2, then fewest pairs at it, then the lowest chain index.
    pub fn best(&self) -> Best {
        let (chain, st) = (0..self.chains.len())
            .map(|k| (k, self.chains[k].status()))
            .min_by_key(|(k, st)| (std::cmp::Reverse(st.best_d2), st.best_count, *k))
            .unwrap();
        Best { d2: st.best_d2, count: st.best_count, net: self.chains[chain].best_net().to_vec(), chain }
    }

    /// Every chain's status.
    pub fn status(&self) -> Vec<Status> {
        self.chains.iter().map(|c| c.status()).collect()
    }

    /// Moves made over all chains.
    pub fn moves(&self) -> u64 {
        self.chains.iter().map(|c| c.status().moves).sum()
    }
}

/// For tests: the energy and the per-point counts of `points` (row-major, s per point) at target
/// D, by brute force over all pairs.
#[cfg(test)]
pub(crate) fn brute_energy(points: &[u32], s: usize, m: u32, target: u64, penalty: Penalty) -> (i64, Vec<u32>) {
    let n = points.len() / s;
    let mut e = 0i64;
    let mut cc = vec![0u32; n];
    for i in 0..n {
        for j in i + 1..n {
            let d2 = crate::distance::dist2(&points[i * s..i * s + s], &points[j * s..j * s + s], m, true);
            if d2 < target {
                e += penalty.weight(target, d2);
                cc[i] += 1;
                cc[j] += 1;
            }
        }
    }
    (e, cc)
}

/// For tests: the books of `core` (energy, per-point counts, the conflict list) agree with a
/// brute-force recomputation over the chain's `points`, and its best (d2, pairs at d2) is that of
/// the `best` net (row-major, s per point).
#[cfg(test)]
pub(crate) fn check_books<M>(core: &Core<M>, points: &[u32], best: &[u32], s: usize, m: u32) -> std::result::Result<(), proptest::test_runner::TestCaseError> {
    use proptest::prop_assert_eq;
    let (e, cc) = brute_energy(points, s, m, core.target, core.params.penalty);
    prop_assert_eq!(core.energy, e);
    prop_assert_eq!(&core.conf.cc, &cc);
    let mut want: Vec<u32> = (0..cc.len() as u32).filter(|&x| cc[x as usize] > 0).collect();
    let mut have = core.conf.bad.clone();
    want.sort();
    have.sort();
    prop_assert_eq!(have, want);
    let md = crate::distance::min_distance2_brute(best, s, m, true);
    prop_assert_eq!((md.d2, md.count), (core.best_d2, core.best_count));
    Ok(())
}

/// For tests: the annealer `make(seed)` after runs of `first` and `then` moves has the same best
/// and the same current nets (`current` of each chain) on 1 thread and on 2, and seed 43 walks
/// elsewhere than seed 42; returns seed 42's best.
#[cfg(test)]
pub(crate) fn check_deterministic<C: AnnealChain>(
    make: impl Fn(u64) -> Annealer<C> + Sync,
    first: u64,
    then: u64,
    current: impl Fn(&C) -> Vec<u32> + Sync,
) -> Best {
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut a = make(seed);
            a.run(first);
            a.run(then);
            (a.best(), a.chains.iter().map(&current).collect::<Vec<_>>())
        })
    };
    let (best, nets) = run(1, 42);
    assert_eq!(run(2, 42), (best.clone(), nets.clone()));
    assert_ne!(run(2, 43).1[0], nets[0]);
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The conflict list always holds exactly the points with a positive count.
        #[test]
        fn conflicts_follow_counts(ops in proptest::collection::vec((0u32..20, any::<bool>()), 1..200)) {
            let mut c = Conflicts::new(20);
            for (z, up) in ops {
                if up { c.cc[z as usize] += 1 } else if c.cc[z as usize] > 0 { c.cc[z as usize] -= 1 }
                c.touch(z);
                let mut have = c.bad.clone();
                have.sort();
                let want: Vec<u32> = (0..20).filter(|&x| c.cc[x as usize] > 0).collect();
                prop_assert_eq!(have, want);
            }
        }
    }

    #[test]
    fn penalty_names_round_trip() {
        for p in [Penalty::Count, Penalty::Linear, Penalty::Quadratic] {
            assert_eq!(Penalty::parse(p.name()).unwrap(), p);
        }
        assert!(Penalty::parse("cubic").is_err());
        assert_eq!(Penalty::Quadratic.weight(10, 7), 1);
        assert_eq!(Penalty::Quadratic.weight(10, 1), 9);
        assert_eq!(Penalty::Linear.weight(10, 7), 3);
    }
}
