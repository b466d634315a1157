//! Point-to-point moves: a motion file of waypoints `(t, z, beta, gamma)` joined by
//! rest-to-rest segments with an analytic profile, sampled at a fixed step.
//!
//! ```toml
//! profile = "quintic"        # quintic (minimum jerk, the default), cubic, or trapezoid
//! # max_acceleration = [0.05, 0.02, 0.02]   # trapezoid only: z (m/s^2), beta, gamma (rad/s^2)
//! dt = 0.01                  # optional sampling step (s); --dt overrides it
//!
//! [[waypoint]]
//! t = 0.0
//! z = 0.45
//! beta = 0.0
//! gamma = 0.0
//! [[waypoint]]
//! t = 8.0
//! z = 0.56
//! beta = 0.02
//! gamma = 0.0
//! ```
//!
//! Each coordinate moves from one waypoint to the next as `q0 + (q1 - q0) s(tau)`,
//! `tau = (t - t0) / T`, with `s` rising from 0 to 1 at rest at both ends; the rates are the
//! exact derivatives of `s`. (Shared by `rpsgen solve`/`report` and the inverse FMU's
//! trajectory mode.)

use std::path::Path;

use serde::Deserialize;

use crate::State;

/// The shape of every segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// `s = 10 tau^3 - 15 tau^4 + 6 tau^5`: minimum jerk, zero velocity and acceleration at
    /// both ends.
    Quintic,
    /// `s = 3 tau^2 - 2 tau^3`: zero velocity at both ends (the acceleration jumps there).
    Cubic,
    /// Constant acceleration `max_acceleration`, coast, constant deceleration (per
    /// coordinate, each in the segment's full duration).
    Trapezoid,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRepr {
    #[serde(default = "default_profile")]
    profile: Profile,
    max_acceleration: Option<[f64; 3]>,
    dt: Option<f64>,
    waypoint: Vec<WaypointRepr>,
}

fn default_profile() -> Profile {
    Profile::Quintic
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WaypointRepr {
    t: f64,
    z: f64,
    beta: f64,
    gamma: f64,
}

/// One segment of a trapezoid move for one coordinate: acceleration `a` (signed) for `ta`
/// seconds, coast, deceleration for `ta` seconds.
#[derive(Clone, Copy, Debug)]
struct Trapezoid {
    a: f64,
    ta: f64,
}

/// A validated motion: at least two waypoints, strictly increasing in t.
#[derive(Debug)]
pub struct Motion {
    pub name: String,
    pub profile: Profile,
    pub dt: Option<f64>,
    /// `(t, [z, beta, gamma])`.
    pub waypoints: Vec<(f64, [f64; 3])>,
    /// Trapezoid profile only: per segment and coordinate.
    trapezoids: Vec<[Trapezoid; 3]>,
}

const COORDS: [&str; 3] = ["z", "beta", "gamma"];

impl Motion {
    /// Reads and validates a motion file; errors name the file and the waypoint or key.
    pub fn load(path: &Path) -> Result<Motion, String> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: cannot read the motion file: {e}"))?;
        Motion::parse(&text, &name)
    }

    // NaN must fail the ordering test: written as a negation on purpose.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn parse(text: &str, name: &str) -> Result<Motion, String> {
        let file: FileRepr = toml::from_str(text).map_err(|e| {
            let at = e.span().map(|s| {
                let before = &text[..s.start.min(text.len())];
                (before.matches('\n').count() + 1, before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1)
            });
            match at {
                Some((l, c)) => format!("{name}:{l}:{c}: {}", e.message().trim()),
                None => format!("{name}: {}", e.message().trim()),
            }
        })?;
        let waypoints: Vec<(f64, [f64; 3])> =
            file.waypoint.iter().map(|w| (w.t, [w.z, w.beta, w.gamma])).collect();
        if waypoints.len() < 2 {
            return Err(format!("{name}: {} [[waypoint]] table(s): a motion needs at least 2", waypoints.len()));
        }
        for (i, (t, q)) in waypoints.iter().enumerate() {
            for (v, key) in std::iter::once((t, "t")).chain(q.iter().zip(COORDS)) {
                if !v.is_finite() {
                    return Err(format!("{name}: waypoint[{}].{key} = {v}: expected a finite number", i + 1));
                }
            }
            if i > 0 && !(*t > waypoints[i - 1].0) {
                return Err(format!(
                    "{name}: waypoint[{}].t = {t}: expected a time after waypoint[{}].t = {} (waypoints must be \
                     strictly increasing in t)",
                    i + 1,
                    i,
                    waypoints[i - 1].0
                ));
            }
        }
        if let Some(dt) = file.dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(format!("{name}: dt = {dt}: expected a positive number of seconds"));
            }
        }
        let trapezoids = match (file.profile, file.max_acceleration) {
            (Profile::Trapezoid, None) => {
                return Err(format!(
                    "{name}: profile = \"trapezoid\" needs max_acceleration = [z, beta, gamma] (m/s^2, rad/s^2)"
                ))
            }
            (Profile::Trapezoid, Some(acc)) => {
                for (a, key) in acc.iter().zip(COORDS) {
                    if !(a.is_finite() && *a > 0.0) {
                        return Err(format!("{name}: max_acceleration ({key}) = {a}: expected an acceleration > 0"));
                    }
                }
                trapezoid_segments(name, &waypoints, &acc)?
            }
            (_, Some(_)) => {
                return Err(format!("{name}: max_acceleration is only used by profile = \"trapezoid\""));
            }
            (_, None) => Vec::new(),
        };
        Ok(Motion { name: name.to_string(), profile: file.profile, dt: file.dt, waypoints, trapezoids })
    }

    /// The state at time `t` (clamped to the motion's span: at rest before and after).
    pub fn state(&self, t: f64) -> State {
        let last = self.waypoints.len() - 1;
        let seg = match self.waypoints.iter().position(|w| w.0 > t) {
            None => return at_rest(self.waypoints[last].1),
            Some(0) => return at_rest(self.waypoints[0].1),
            Some(k) => k - 1,
        };
        self.segment_state(seg, t)
    }

    fn segment_state(&self, seg: usize, t: f64) -> State {
        let (t0, q0) = self.waypoints[seg];
        let (t1, q1) = self.waypoints[seg + 1];
        let big_t = t1 - t0;
        let mut s = State::default();
        for k in 0..3 {
            let d = q1[k] - q0[k];
            let (q, qd, qdd) = match self.profile {
                Profile::Quintic | Profile::Cubic => {
                    let tau = ((t - t0) / big_t).clamp(0.0, 1.0);
                    let (p, dp, ddp) = if self.profile == Profile::Quintic {
                        let t2 = tau * tau;
                        (
                            t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
                            30.0 * t2 * (1.0 - 2.0 * tau + t2),
                            60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
                        )
                    } else {
                        (tau * tau * (3.0 - 2.0 * tau), 6.0 * tau * (1.0 - tau), 6.0 - 12.0 * tau)
                    };
                    (q0[k] + d * p, d * dp / big_t, d * ddp / (big_t * big_t))
                }
                Profile::Trapezoid => {
                    let Trapezoid { a, ta } = self.trapezoids[seg][k];
                    let u = (t - t0).clamp(0.0, big_t);
                    if a == 0.0 {
                        (q0[k], 0.0, 0.0)
                    } else if u < ta {
                        (q0[k] + 0.5 * a * u * u, a * u, a)
                    } else if u <= big_t - ta {
                        (q0[k] + a * ta * (u - 0.5 * ta), a * ta, 0.0)
                    } else {
                        let r = big_t - u;
                        (q1[k] - 0.5 * a * r * r, a * r, -a)
                    }
                }
            };
            s.q[k] = q;
            s.qd[k] = qd;
            s.qdd[k] = qdd;
        }
        s
    }

    /// The sample times: from the first waypoint in steps of `dt`, and the last waypoint.
    pub fn sample_times(&self, dt: f64) -> Result<Vec<f64>, String> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("--dt {dt}: expected a positive number of seconds"));
        }
        let (first, last) = (self.waypoints[0].0, self.waypoints[self.waypoints.len() - 1].0);
        let steps = ((last - first) / dt * (1.0 + 1e-12)).floor();
        if steps > 1e8 {
            return Err(format!("{}: {steps} samples at dt = {dt} s: at most 1e8", self.name));
        }
        let mut times: Vec<f64> = (0..=steps as usize).map(|k| first + k as f64 * dt).collect();
        if last - times[times.len() - 1] > 1e-9 * dt {
            times.push(last);
        } else {
            let n = times.len();
            times[n - 1] = last;
        }
        Ok(times)
    }
}

fn at_rest(q: [f64; 3]) -> State {
    State { q, ..State::default() }
}

/// The accelerating phase of every segment and coordinate, or an error naming the segment
/// that `max_acceleration` cannot complete in its time.
fn trapezoid_segments(name: &str, w: &[(f64, [f64; 3])], acc: &[f64; 3]) -> Result<Vec<[Trapezoid; 3]>, String> {
    let mut out = Vec::with_capacity(w.len() - 1);
    for seg in 0..w.len() - 1 {
        let big_t = w[seg + 1].0 - w[seg].0;
        let mut tr = [Trapezoid { a: 0.0, ta: 0.0 }; 3];
        for k in 0..3 {
            let d = w[seg + 1].1[k] - w[seg].1[k];
            if d == 0.0 {
                continue;
            }
            let need = 4.0 * d.abs() / (big_t * big_t);
            if acc[k] < need {
                return Err(format!(
                    "{name}: waypoint[{}] to waypoint[{}] (t = {} to {} s): {} moves by {d} in {big_t} s, which \
                     needs max_acceleration ({}) >= {need} (given {})",
                    seg + 1,
                    seg + 2,
                    w[seg].0,
                    w[seg + 1].0,
                    COORDS[k],
                    COORDS[k],
                    acc[k]
                ));
            }
            let ta = 0.5 * big_t - (0.25 * big_t * big_t - d.abs() / acc[k]).max(0.0).sqrt();
            tr[k] = Trapezoid { a: acc[k].copysign(d), ta };
        }
        out.push(tr);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(profile: &str, extra: &str) -> Motion {
        let text = format!(
            "profile = \"{profile}\"\n{extra}\n[[waypoint]]\nt = 1.0\nz = 0.45\nbeta = 0.0\ngamma = 0.01\n\
             [[waypoint]]\nt = 9.0\nz = 0.56\nbeta = 0.02\ngamma = 0.01\n[[waypoint]]\nt = 12.0\nz = 0.5\nbeta = -0.01\ngamma = 0.0\n"
        );
        Motion::parse(&text, "m.toml").unwrap()
    }

    /// The quintic segment against its closed form `q0 + D (10 u^3 - 15 u^4 + 6 u^5)`,
    /// written here as the polynomial in t, at the knots and inside; rest at both ends.
    #[test]
    fn quintic_matches_the_closed_form() {
        let m = motion("quintic", "");
        let (t0, t1, q0, q1) = (1.0, 9.0, 0.45, 0.56);
        let (d, big_t) = (q1 - q0, t1 - t0);
        for k in 0..=80 {
            let t = t0 + big_t * k as f64 / 80.0;
            let u = (t - t0) / big_t;
            let want = q0 + d * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5));
            let want_d = d / big_t * (30.0 * u.powi(2) - 60.0 * u.powi(3) + 30.0 * u.powi(4));
            let want_dd = d / (big_t * big_t) * (60.0 * u - 180.0 * u.powi(2) + 120.0 * u.powi(3));
            let s = m.state(t);
            assert!((s.q[0] - want).abs() <= 1e-12, "t = {t}: {} vs {want}", s.q[0]);
            assert!((s.qd[0] - want_d).abs() <= 1e-12, "t = {t}");
            assert!((s.qdd[0] - want_dd).abs() <= 1e-12, "t = {t}");
            assert_eq!(s.q[2], 0.01, "gamma does not move in the first segment");
        }
        for t in [t0, t1, 12.0] {
            let s = m.state(t);
            assert!(s.qd.iter().chain(&s.qdd).all(|v| v.abs() <= 1e-15), "not at rest at t = {t}: {s:?}");
        }
        assert_eq!(m.state(9.0).q, [0.56, 0.02, 0.01]);
    }

    #[test]
    fn cubic_and_trapezoid_reach_the_waypoints_at_rest() {
        let cubic = motion("cubic", "");
        let trap = motion("trapezoid", "max_acceleration = [0.05, 0.02, 0.02]");
        for m in [&cubic, &trap] {
            for (t, q) in &m.waypoints {
                let s = m.state(*t);
                for k in 0..3 {
                    assert!((s.q[k] - q[k]).abs() <= 1e-15 && s.qd[k].abs() <= 1e-15, "{:?} at t = {t}: {s:?}", m.profile);
                }
            }
        }
        // The trapezoid's velocity is the integral of its acceleration: check the midpoint
        // and the coasting speed of z in the first segment.
        let Trapezoid { a, ta } = trap.trapezoids[0][0];
        let s = trap.state(1.0 + 4.0);
        assert!((s.qd[0] - a * ta).abs() < 1e-15 && s.qdd[0] == 0.0);
        assert!((s.q[0] - 0.505).abs() < 1e-12, "midpoint {}", s.q[0]);
    }

    #[test]
    fn bad_motion_files_name_the_problem() {
        let cases = [
            ("[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n", "1 [[waypoint]] table(s)"),
            (
                "[[waypoint]]\nt = 1.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 1.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n",
                "waypoint[2].t = 1: expected a time after waypoint[1].t = 1",
            ),
            ("profile = \"sine\"\n[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n", "m.toml:1:11: unknown variant `sine`"),
            ("[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\n", "missing field `gamma`"),
            (
                "profile = \"trapezoid\"\nmax_acceleration = [0.001, 1.0, 1.0]\n[[waypoint]]\nt = 0.0\nz = 0.45\nbeta = 0.0\ngamma = 0.0\n\
                 [[waypoint]]\nt = 2.0\nz = 0.56\nbeta = 0.0\ngamma = 0.0\n",
                "z moves by 0.1100",
            ),
        ];
        for (text, want) in cases {
            let e = Motion::parse(text, "m.toml").unwrap_err();
            assert!(e.contains(want), "{e:?} lacks {want:?}");
        }
    }
}
