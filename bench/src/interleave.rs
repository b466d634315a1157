//! Timing that survives a noisy machine: every row is timed in short batches, the rows taking
//! turns (in a rotating order) for many rounds, so that a burst of load from elsewhere hits
//! all rows alike; ratios are then taken within each round. Used by benches/interleaved.rs
//! (the engines against the reference and CasADi) and benches/linearize.rs (the linearization
//! kernel against one forward evaluation).

use std::time::{Duration, Instant};

use crate::inputs::N_STATES;

/// Target duration of one batch: long against the timer, short against load bursts.
pub const BATCH: Duration = Duration::from_micros(400);

/// `n` evaluations of one row, returning the elapsed time.
pub type Batch<'a> = Box<dyn FnMut(u64) -> Duration + 'a>;

/// A row: a monomorphic loop of `n` evaluations around `eval(state index)`, over the
/// benchmark states in turn.
pub fn row<'a>(mut eval: impl FnMut(usize) + 'a) -> Batch<'a> {
    Box::new(move |n| {
        let start = Instant::now();
        let mut i = 0;
        for _ in 0..n {
            i = (i + 1) & (N_STATES - 1);
            eval(i);
        }
        start.elapsed()
    })
}

/// The median (the upper one of an even count); sorts `v`.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Sizes each batch to about [`BATCH`] (after a warm-up), then runs `rounds` rounds, the rows
/// in an order rotating by one each round. Returns each row's ns per evaluation, one value
/// per round, in round order.
pub fn run(batches: &mut [Batch], rounds: usize) -> Vec<Vec<f64>> {
    let n: Vec<u64> = batches
        .iter_mut()
        .map(|b| {
            b(1000);
            let t = b(1000);
            ((BATCH.as_secs_f64() / (t.as_secs_f64() / 1000.0)) as u64).max(10)
        })
        .collect();
    let k = batches.len();
    let mut ns = vec![Vec::with_capacity(rounds); k];
    for round in 0..rounds {
        for j in 0..k {
            let r = (round + j) % k;
            let t = batches[r](n[r]);
            ns[r].push(t.as_secs_f64() * 1e9 / n[r] as f64);
        }
    }
    ns
}
