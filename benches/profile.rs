//! Profiling runs of the core (timings and tree shapes, no assertions): the former `#[ignore]`
//! profile tests. `cargo run --release -p tmsnets --example profile -- <what> [args]`, with
//! <what> one of: matrix [FLOOR] [SAMPLE] [SWAP], matrix-full [M] [SWAP] [FLOOR], matrix3, climb3 [M], digital [M] [STEPS] [RESTARTS]
//! [TEMP], distance [M].

use std::time::Instant;
use tmsnets::construct::new_construction;
use tmsnets::distance::min_distance2;
use tmsnets::f2::anti_identity;
use tmsnets::net::DigitalNet;
use tmsnets::search::matrix::{MatrixSearch, Space};
use tmsnets::search::matrix3::{self, Matrix3Search};
use tmsnets::search::{merge, total_stats, ShardedSearch, StopToken};

fn arg<T: std::str::FromStr>(args: &[String], i: usize, default: T) -> T {
    args.get(i).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The t = 0 search, with (swap = 1) or without (0) the axis-swap reduction.
fn t0_search(m: u32, swap: u32) -> MatrixSearch {
    let s = MatrixSearch::new(m, Space::T0).unwrap();
    if swap == 0 { s.without_swap_symmetry() } else { s }
}

/// Nodes per depth for a few m = 8 shards of the t = 0 matrix search, spread evenly over the 16384
/// shards of depth 2.
fn matrix(floor: u64, sample: usize, swap: u32) {
    let s = t0_search(8, swap);
    let sh = s.shards(2);
    let pick: Vec<Vec<u32>> = (0..sample).map(|i| sh[i * sh.len() / sample].clone()).collect();
    let t = Instant::now();
    let res = s.run_shards(&pick, floor, &StopToken::new());
    let st = total_stats(&res);
    let best = res.iter().filter_map(|r| r.best).max();
    println!("floor {floor}: {sample} of {} shards in {:?}, best {best:?}, nodes by depth {:?}", sh.len(), t.elapsed(), &st.by_depth[..9]);
}

/// The whole t = 0 search at m (depth-2 shards, one batch): time, nodes, maximum, optima.
fn matrix_full(m: u32, swap: u32, floor: u64) {
    let s = t0_search(m, swap);
    let t = Instant::now();
    let r = merge(&s.run_shards(&s.shards(2), floor, &StopToken::new()));
    println!("m={m} swap={swap} floor {floor}: {:?}, best {:?}, {} optima, {} nodes, {} leaves, by depth {:?}", t.elapsed(), r.best, r.optima.len(), r.stats.nodes, r.stats.leaves, &r.stats.by_depth[..m as usize + 1]);
}

/// The whole 3-D search for m = 4 and 5, with its nodes per depth.
fn matrix3_search() {
    for m in 4..=5 {
        let s = Matrix3Search::new(m).unwrap();
        let t = Instant::now();
        let r = merge(&s.run_shards(&s.shards(2), 1, &StopToken::new()));
        println!("m={m} {:?} best {:?} optima {} by depth {:?}", t.elapsed(), r.best, r.optima.len(), &r.stats.by_depth[..2 * m as usize + 1]);
    }
}

/// One 3-D evaluation and a short climb at a large m.
fn climb3(m: u32) {
    let t = Instant::now();
    let c = matrix3::climb(m, 1, "gk08", 20).unwrap();
    println!("m={m}: 20 climb steps {:?}, d2 {} count {}", t.elapsed(), c.d2, c.count);
    let t = Instant::now();
    println!("evaluate {:?} in {:?}", matrix3::evaluate(&c.cols, m).unwrap(), t.elapsed());
}

fn digital(m: u32, steps: u64, restarts: usize, temp: f64) {
    let t = Instant::now();
    for c in tmsnets::search::digital::climbs(m, 1, restarts, steps, temp).unwrap() {
        println!("m={m} {} d2={} count={} shift={} c2={:?} ({:?})", c.start, c.d2, c.count, c.shift, c.c2, t.elapsed());
    }
}

/// The 2-D minimum distance of the paper's net at m (u32 and i64 input), and point generation.
fn distance(m: u32, repeats: usize) {
    let net = DigitalNet::new(m, vec![anti_identity(m), new_construction(m).unwrap()]).unwrap();
    let t = Instant::now();
    let pts = net.points();
    println!("generate 2^{m} points {:?}", t.elapsed());
    let wide: Vec<i64> = pts.iter().map(|&v| v as i64).collect();
    for _ in 0..repeats {
        let t = Instant::now();
        let a = min_distance2(&pts, 2, m, true).unwrap();
        let t1 = t.elapsed();
        let t = Instant::now();
        let b = min_distance2(&wide, 2, m, true).unwrap();
        println!("u32 {t1:?} i64 {:?} d2 {} {}", t.elapsed(), a.d2, b.d2);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("matrix") => matrix(arg(&args, 1, 208), arg(&args, 2, 8), arg(&args, 3, 1)),
        Some("matrix-full") => matrix_full(arg(&args, 1, 6), arg(&args, 2, 1), arg(&args, 3, 1)),
        Some("matrix3") => matrix3_search(),
        Some("climb3") => climb3(arg(&args, 1, 16)),
        Some("digital") => digital(arg(&args, 1, 8), arg(&args, 2, 20000), arg(&args, 3, 2), arg(&args, 4, 0.02)),
        Some("distance") => distance(arg(&args, 1, 20), 3),
        _ => println!("usage: profile matrix [FLOOR] [SAMPLE] [SWAP] | matrix-full [M] [SWAP] [FLOOR] | matrix3 | climb3 [M] | digital [M] [STEPS] [RESTARTS] [TEMP] | distance [M]"),
    }
}
