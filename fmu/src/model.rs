//! The dynamics behind both FMUs: evaluation of the outputs and the RK4 integrator of the
//! forward FMU. Pure functions of validated parameters and plain values, so that instances
//! share nothing.

use std::path::Path;
use std::sync::Arc;

use rps3_model::motion::Motion;
use rps3_model::{
    DesignOutput, EvalError, InverseJacobians, InverseOutput, Linearization, PaperTrajectory, Params, State,
};

// The kernels: the generated code. rps3-reference has the same API; this one line chooses.
use rps3_generated as engine;

/// Inverse dynamics of one state.
pub fn inverse(p: &Params, s: &State) -> Result<InverseOutput, EvalError> {
    engine::inverse_dynamics(p, s)
}

/// Every design output of one state (MODEL.md sections 6, 11, 12): the motion outputs and
/// the joint reactions from one kernel (the design kernel, which computes the inverse
/// dynamics on the way), the hydraulic quantities when `p` has a `[hydraulics]` table.
pub fn design(p: &Params, s: &State) -> Result<DesignOutput, EvalError> {
    engine::design_outputs(p, s)
}

/// `dF/dq`, `dF/dqd` and `M = dF/dqdd` at a state (MODEL.md section 13): the jacobians
/// kernel's exact symbolic derivatives.
pub fn jacobians(p: &Params, s: &State) -> Result<InverseJacobians, EvalError> {
    engine::inverse_jacobians(p, s)
}

/// `A`, `B` of the force-driven forward dynamics at `(q, qd)` with the forces `force`
/// (MODEL.md section 13): the linearize kernel's exact symbolic derivatives.
pub fn linearize(p: &Params, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<Linearization, EvalError> {
    engine::linearize(p, q, qd, force)
}

/// `qdd` for the forces `force` at `(q, qd)`.
pub fn accel(
    p: &Params,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<[f64; 3], EvalError> {
    Ok(engine::forward_dynamics(p, q, qd, force)?.qdd)
}

/// The forces that hold `start = (q, qd)` with zero acceleration, `h(q, qd)`; NaN if the
/// start state cannot be evaluated (the description then carries no usable start value
/// and the FMU refuses the start state with a logged reason at initialization).
pub fn holding_forces(p: &Params, start: &[f64; 6]) -> [f64; 3] {
    let s = State {
        q: [start[0], start[1], start[2]],
        qd: [start[3], start[4], start[5]],
        qdd: [0.0; 3],
    };
    inverse(p, &s).map(|o| o.force).unwrap_or([f64::NAN; 3])
}

/// The built-in trajectory of the inverse FMU.
pub fn paper(z0: f64, beta_amplitude: f64, gamma_amplitude: f64, omega: f64, t: f64) -> State {
    PaperTrajectory {
        z0,
        beta_amplitude,
        gamma_amplitude,
        omega,
    }
    .state(t)
}

/// A motion file read for the inverse FMU's trajectory mode: where it came from, its text
/// (so that an FMU state holds the motion itself and restores without the file) and the
/// parsed motion.
#[derive(Debug, Clone)]
pub struct LoadedMotion {
    /// The path the file was read from (absolute, or inside the resources folder).
    pub path: String,
    pub text: String,
    pub motion: Arc<Motion>,
}

impl PartialEq for LoadedMotion {
    fn eq(&self, other: &LoadedMotion) -> bool {
        self.path == other.path && self.text == other.text
    }
}

impl LoadedMotion {
    /// Parses `text` (the file read from `path`); the errors name `path`.
    pub fn from_text(path: String, text: String) -> Result<LoadedMotion, String> {
        let motion = Motion::parse(&text, &path)?;
        Ok(LoadedMotion { path, text, motion: Arc::new(motion) })
    }

    /// Reads the motion file `name` (a file in the resources folder `resources`, or an
    /// absolute path) and checks it: a valid motion file whose every waypoint is inside the
    /// workspace of `p`, as `rpsgen solve --motion` checks it. The errors name the file and
    /// the problem.
    pub fn load(resources: Option<&Path>, name: &str, p: &Params) -> Result<LoadedMotion, String> {
        let given = Path::new(name);
        let path = if given.is_absolute() {
            given.to_path_buf()
        } else {
            match resources {
                Some(dir) => dir.join(given),
                None => {
                    return Err(format!(
                        "motion_file = {name:?}: a relative name is looked up in the FMU's resources folder, and the importer gave no fmuResourceLocation; give an absolute path"
                    ))
                }
            }
        };
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("motion_file = {name:?}: {shown}: cannot read the motion file: {e}"))?;
        let loaded = LoadedMotion::from_text(shown, text).map_err(|e| format!("motion_file = {name:?}: {e}"))?;
        check_waypoints(p, &loaded.motion).map_err(|e| format!("motion_file = {name:?}: {e}"))?;
        Ok(loaded)
    }
}

/// Every waypoint of `m` inside the workspace of `p` (the check of `rpsgen solve --motion`):
/// the position kinematics of each waypoint against the limits.
pub fn check_waypoints(p: &Params, m: &Motion) -> Result<(), String> {
    let flat = p.to_array();
    for (i, (t, q)) in m.waypoints.iter().enumerate() {
        let kin = rps3_model::home_pose(&flat, q);
        p.workspace()
            .check(q, &kin.leg_len, kin.det_ja)
            .map_err(|e| format!("{}: waypoint[{}] (t = {t} s) is outside the workspace: {e}", m.name, i + 1))?;
    }
    Ok(())
}

/// Actuator forces as a function of time within one communication step:
/// `F(t) = F0 + F' (t - t0) + F'' (t - t0)^2 / 2` (input derivatives, zero unless set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceSignal {
    pub t0: f64,
    pub value: [f64; 3],
    /// `derivs[order - 1][i]` for orders 1 and 2.
    pub derivs: [[f64; 3]; 2],
}

impl ForceSignal {
    pub fn at(&self, t: f64) -> [f64; 3] {
        let dt = t - self.t0;
        std::array::from_fn(|i| {
            self.value[i] + self.derivs[0][i] * dt + 0.5 * self.derivs[1][i] * dt * dt
        })
    }
}

/// Why a step failed: the state that was refused, where in the step it was met, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepError {
    /// The time of the refused state.
    pub t: f64,
    /// 1 to 4: that RK4 stage of a sub-step; 5: the state at the end of the last sub-step.
    pub stage: u8,
    /// The refused (q, qd).
    pub x: X,
    pub error: EvalError,
}

pub type X = [f64; 6];

fn rhs(p: &Params, x: &X, f: &[f64; 3]) -> Result<X, EvalError> {
    let q = [x[0], x[1], x[2]];
    let qd = [x[3], x[4], x[5]];
    let qdd = accel(p, &q, &qd, f)?;
    Ok([qd[0], qd[1], qd[2], qdd[0], qdd[1], qdd[2]])
}

fn axpy(x: &X, a: f64, k: &X) -> X {
    std::array::from_fn(|i| x[i] + a * k[i])
}

/// The most RK4 sub-steps one `fmi2DoStep` may take (10 s of work at about 1 µs each).
pub const MAX_SUB_STEPS: f64 = 1e7;

/// Integrates `x = (q, qd)` from `t0` to `t0 + h` with classical RK4 sub-steps of at most
/// `max_step`; the sub-step times are `t0 + k max_step`, and the last sub-step is shortened
/// so that it ends exactly on `t0 + h` (no drift of the communication grid).
///
/// A sub-step remainder below 1e-9 `max_step` is merged into the previous sub-step instead
/// of producing a degenerate step of a few ulps.
///
/// Every state the integrator evaluates is checked against the workspace (MODEL.md section
/// 14): the four stage states of every sub-step (the kernels check each evaluation) and the
/// state the step ends in. The first refused one ends the step with a [`StepError`]. Since
/// every checked state has `det JA / det JA(home) >= limits.det_ja_ratio > 0`, a sign change
/// of det JA between two checked states (a jump across a singular pose onto another
/// assembly branch) is refused by the ratio check of the state after it.
pub fn rk4(
    p: &Params,
    x0: &X,
    t0: f64,
    h: f64,
    max_step: f64,
    force: &ForceSignal,
) -> Result<X, StepError> {
    let t_end = t0 + h;
    let n_full = (h / max_step * (1.0 + 1e-12)).floor() as u64;
    let rem = h - n_full as f64 * max_step;
    let n = if rem > 1e-9 * max_step || n_full == 0 {
        n_full + 1
    } else {
        n_full
    };
    let mut x = *x0;
    let mut t = t0;
    for k in 1..=n {
        let t_next = if k == n {
            t_end
        } else {
            t0 + k as f64 * max_step
        };
        let dt = t_next - t;
        let stage = |stage: u8, ts: f64, xs: X| {
            rhs(p, &xs, &force.at(ts)).map_err(|error| StepError {
                t: ts,
                stage,
                x: xs,
                error,
            })
        };
        let k1 = stage(1, t, x)?;
        let k2 = stage(2, t + dt / 2.0, axpy(&x, dt / 2.0, &k1))?;
        let k3 = stage(3, t + dt / 2.0, axpy(&x, dt / 2.0, &k2))?;
        let k4 = stage(4, t_next, axpy(&x, dt, &k3))?;
        x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t = t_next;
    }
    // The end state: the next step's first stage would check it too, but the communication
    // point must not hold a state outside the workspace.
    check_state(p, &x).map_err(|error| StepError {
        t: t_end,
        stage: 5,
        x,
        error,
    })?;
    Ok(x)
}

/// Checks `(q, qd)` the way every evaluation does (finite values, the workspace of MODEL.md
/// section 14) by evaluating its kinematics and forces at rest.
pub fn check_state(p: &Params, x: &X) -> Result<InverseOutput, EvalError> {
    inverse(
        p,
        &State {
            q: [x[0], x[1], x[2]],
            qd: [x[3], x[4], x[5]],
            qdd: [0.0; 3],
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The forces h(q, 0) keep a platform at rest where it is: RK4 must not drift.
    #[test]
    fn holding_forces_hold_a_state_at_rest() {
        let p = Params::paper();
        let x0 = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0];
        let f = holding_forces(&p, &x0);
        let sig = ForceSignal {
            t0: 0.0,
            value: f,
            derivs: [[0.0; 3]; 2],
        };
        let x = rk4(&p, &x0, 0.0, 0.5, 1e-3, &sig).unwrap();
        for i in 0..6 {
            assert!(
                (x[i] - x0[i]).abs() < 1e-12,
                "x[{i}] = {} drifted from {}",
                x[i],
                x0[i]
            );
        }
    }

    /// A sub-step whose middle stages are inside the workspace and whose last stage is past
    /// the singular pose near beta = 0.245 rad (det JA of the other sign) is refused there.
    #[test]
    fn a_stage_state_across_the_singularity_is_refused_by_its_negative_ratio() {
        let p = Params::paper();
        let home = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0];
        let sig = ForceSignal {
            t0: 0.0,
            value: holding_forces(&p, &home),
            derivs: [[0.0; 3]; 2],
        };
        let x0 = [0.516, 0.165, 0.0, 0.0, 1.0, 0.0];
        let e = rk4(&p, &x0, 0.0, 0.1, 0.1, &sig).unwrap_err();
        assert_eq!((e.stage, e.t), (4, 0.1), "{e:?}");
        let EvalError::Workspace(w) = e.error else {
            panic!("{e:?}")
        };
        assert_eq!(w.limit, rps3_model::Limit::DetJaRatio);
        assert!(w.value < 0.0, "{w}");
        // The same step in ten sub-steps meets the ratio limit before the sign change.
        let e = rk4(&p, &x0, 0.0, 0.1, 0.01, &sig).unwrap_err();
        let EvalError::Workspace(w) = e.error else {
            panic!("{e:?}")
        };
        assert!(w.value > 0.0 && w.value < 0.05 && e.t < 0.1, "{e:?}");
    }

    #[test]
    fn the_last_substep_lands_on_the_communication_point() {
        // A force that ramps: the state after two half steps equals one full step only if
        // the sub-step grid restarts at each communication point and lands exactly.
        let p = Params::paper();
        let x0 = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0];
        let f = holding_forces(&p, &x0);
        let sig = ForceSignal {
            t0: 0.0,
            value: [f[0] + 50.0, f[1], f[2]],
            derivs: [[0.0; 3]; 2],
        };
        let one = rk4(&p, &x0, 0.0, 0.0025, 1e-3, &sig).unwrap();
        // 0.0025 = 2 full sub-steps + a shortened one of 0.0005.
        let a = rk4(&p, &x0, 0.0, 0.002, 1e-3, &sig).unwrap();
        let b = rk4(&p, &a, 0.002, 0.0005, 1e-3, &sig).unwrap();
        for i in 0..6 {
            assert!(
                (one[i] - b[i]).abs() <= 1e-15 * (1.0 + one[i].abs()),
                "component {i}: {} vs {}",
                one[i],
                b[i]
            );
        }
        assert!(one[0] > x0[0], "a pushing force must lift the platform");
    }
}
