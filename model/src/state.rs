//! Motion states and the paper's trajectory (MODEL.md section 8, Table 3).

/// A point of a motion: the independent coordinates `q = (z, beta, gamma)` (m, rad) and
/// their first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub q: [f64; 3],
    pub qd: [f64; 3],
    pub qdd: [f64; 3],
}

/// Names of the nine state values in [`State::to_array`] order (also the trajectory CSV
/// column names and the inverse-dynamics FMU's input names).
pub const STATE_NAMES: [&str; 9] =
    ["z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"];

impl State {
    /// `q, qd, qdd` in one array (the C ABI's and the kernels' state layout).
    #[inline]
    pub fn to_array(&self) -> [f64; 9] {
        let mut a = [0.0; 9];
        a[..3].copy_from_slice(&self.q);
        a[3..6].copy_from_slice(&self.qd);
        a[6..].copy_from_slice(&self.qdd);
        a
    }

    #[inline]
    pub fn from_array(a: &[f64; 9]) -> State {
        State {
            q: [a[0], a[1], a[2]],
            qd: [a[3], a[4], a[5]],
            qdd: [a[6], a[7], a[8]],
        }
    }

    /// The nominal pose of MODEL.md section 9 at rest: `q = (0.516, 0, 0)`.
    pub fn nominal() -> State {
        State { q: [0.516, 0.0, 0.0], ..State::default() }
    }
}

/// The paper's Table 3 trajectory, generalised: `z = z0`, `beta = A_b sin(omega t)`,
/// `gamma = A_g cos(omega t)`, with analytic derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTrajectory {
    pub z0: f64,
    pub beta_amplitude: f64,
    pub gamma_amplitude: f64,
    pub omega: f64,
}

impl Default for PaperTrajectory {
    fn default() -> Self {
        PaperTrajectory { z0: 0.516, beta_amplitude: 0.03, gamma_amplitude: 0.03, omega: 1.0 }
    }
}

impl PaperTrajectory {
    pub fn state(&self, t: f64) -> State {
        let (s, c) = (self.omega * t).sin_cos();
        let (ab, ag, w) = (self.beta_amplitude, self.gamma_amplitude, self.omega);
        State {
            q: [self.z0, ab * s, ag * c],
            qd: [0.0, ab * w * c, -ag * w * s],
            qdd: [0.0, -ab * w * w * s, -ag * w * w * c],
        }
    }
}

/// The paper's trajectory (MODEL.md section 8) at time `t` (s).
pub fn paper_state(t: f64) -> State {
    PaperTrajectory::default().state(t)
}
