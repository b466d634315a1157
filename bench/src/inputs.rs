//! The inputs of every row: the paper's parameters and 64 states of the paper trajectory.
//! One definition, so the criterion rows and the callgrind drivers time the same work.

use rps3_model::{paper_state, State};

/// Number of distinct states the rows cycle through (a power of two: the index wraps with a mask).
pub const N_STATES: usize = 64;

/// Time step between the states, in s: 64 x 0.3 s covers three periods of the trajectory.
pub const DT: f64 = 0.3;

/// The states the benchmarks cycle through.
pub fn states() -> Vec<State> {
    (0..N_STATES).map(|k| paper_state(k as f64 * DT)).collect()
}

/// Constant forces for forward dynamics: near the static forces of the paper's pose.
pub const FORCE: [f64; 3] = [8600.0, 4700.0, 4700.0];
