//! `rpsgen linearize`: the exact linearization of MODEL.md section 13 at a state (JSON), or
//! its eigenvalues along a motion (CSV, and a plot of the largest real part).

use std::io::Write as _;
use std::path::PathBuf;

use rps3_model::{EvalError, Params, State};

use crate::input::InputArgs;
use crate::trajectory::Row;

#[derive(clap::Args, Debug)]
pub struct LinearizeArgs {
    /// The state: z,beta,gamma,zd,betad,gammad[,zdd,betadd,gammadd] (m, rad, s; qdd
    /// defaults to 0). Prints JSON. Without it, a motion (--paper, --trajectory, --motion)
    /// gives the eigenvalues along it as CSV.
    #[arg(long, value_name = "Z,BETA,...", allow_hyphen_values = true)]
    pub state: Option<String>,
    /// The actuator forces u = F1,F2,F3 (N); default: the inverse dynamics of the state.
    #[arg(long, value_name = "F1,F2,F3", requires = "state", allow_hyphen_values = true)]
    pub force: Option<String>,
    /// Robot parameter file (.toml or .json); default: the paper's robot.
    #[arg(long = "params", value_name = "FILE")]
    pub state_params: Option<PathBuf>,
    #[command(flatten)]
    pub motion: MotionSource,
    /// The eigenvalues' CSV (with a motion); default: standard output.
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Draw the largest real part of the eigenvalues along the motion into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// A motion to linearize along (the same sources as `solve`, without --params, which the
/// command takes itself).
#[derive(clap::Args, Debug)]
pub struct MotionSource {
    /// Trajectory CSV (as for `solve`).
    #[arg(long, value_name = "FILE.csv", conflicts_with = "state")]
    pub trajectory: Option<PathBuf>,
    /// The paper's trajectory.
    #[arg(long, conflicts_with = "state")]
    pub paper: bool,
    /// A motion file of waypoints (as for `solve`).
    #[arg(long, value_name = "FILE.toml", conflicts_with = "state")]
    pub motion: Option<PathBuf>,
    /// End time of the paper trajectory (s).
    #[arg(long, value_name = "S", default_value_t = 20.0)]
    pub t_end: f64,
    /// Time step of the paper trajectory or of the motion's samples (s).
    #[arg(long, value_name = "S")]
    pub dt: Option<f64>,
}

/// Everything the JSON holds for one state.
pub struct AtState {
    pub lin: rps3_model::Linearization,
    pub jac: rps3_model::InverseJacobians,
    /// Sorted by real part, descending (then imaginary part, descending).
    pub eigenvalues: Vec<(f64, f64)>,
}

/// The eigenvalues of A, sorted by real part (descending).
pub fn eigenvalues(a: &[[f64; 6]; 6]) -> Vec<(f64, f64)> {
    let m = nalgebra::Matrix6::from_fn(|r, c| a[r][c]);
    let mut ev: Vec<(f64, f64)> = m.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
    ev.sort_by(|x, y| y.0.total_cmp(&x.0).then(y.1.total_cmp(&x.1)));
    ev
}

/// The linearization at `s` with forces `u` (default: the inverse dynamics of `s`).
pub fn at_state(p: &Params, s: &State, u: Option<[f64; 3]>) -> Result<AtState, EvalError> {
    let u = match u {
        Some(u) => u,
        None => rps3_generated::inverse_dynamics(p, s)?.force,
    };
    let lin = rps3_generated::linearize(p, &s.q, &s.qd, &u)?;
    let jac = rps3_generated::inverse_jacobians(p, s)?;
    Ok(AtState { eigenvalues: eigenvalues(&lin.a), lin, jac })
}

fn numbers(text: &str, what: &str, allowed: &[usize]) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|c| c.trim().parse::<f64>().map_err(|_| format!("{what} {text}: {c:?} is not a number")))
        .collect::<Result<_, _>>()?;
    if !allowed.contains(&v.len()) {
        return Err(format!("{what} {text}: {} values, expected {}", v.len(), allowed.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" or ")));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{what} {text}: {x} is not finite"));
    }
    Ok(v)
}

fn matrix_json<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> serde_json::Value {
    serde_json::Value::Array(m.iter().map(|row| row.iter().map(|v| serde_json::json!(v)).collect()).collect())
}

pub fn run(args: &LinearizeArgs) -> Result<(), String> {
    let params = match &args.state_params {
        Some(path) => Params::load(path).map_err(|e| e.to_string())?,
        None => Params::paper(),
    };
    if let Some(text) = &args.state {
        let v = numbers(text, "--state", &[6, 9])?;
        let mut a = [0.0; 9];
        a[..v.len()].copy_from_slice(&v);
        let s = State::from_array(&a);
        let u = match &args.force {
            Some(f) => {
                let v = numbers(f, "--force", &[3])?;
                Some([v[0], v[1], v[2]])
            }
            None => None,
        };
        let r = at_state(&params, &s, u).map_err(|e| format!("--state {text}: {e}"))?;
        let json = serde_json::json!({
            "A": matrix_json(&r.lin.a),
            "B": matrix_json(&r.lin.b),
            "M": matrix_json(&r.jac.mass_matrix),
            "dF_dq": matrix_json(&r.jac.df_dq),
            "dF_dqd": matrix_json(&r.jac.df_dqd),
            "eigenvalues": r.eigenvalues.iter().map(|(re, im)| serde_json::json!([re, im])).collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&json).expect("numbers serialise") + "\n";
        return write_out(args, &text);
    }
    let m = Some(&args.motion).filter(|m| m.paper || m.trajectory.is_some() || m.motion.is_some()).ok_or(
        "linearize needs --state z,beta,gamma,zd,betad,gammad[,zdd,betadd,gammadd], or a motion: --paper, --trajectory FILE.csv or --motion FILE.toml",
    )?;
    let input = InputArgs {
        params: args.state_params.clone(),
        trajectory: m.trajectory.clone(),
        paper: m.paper,
        motion: m.motion.clone(),
        derive: None,
        delimiter: ',',
        decimal_comma: false,
        t_end: m.t_end,
        dt: m.dt,
    };
    let (mut source, name) = input.open_source(&params)?;
    let mut text = String::from("t,lambda_max");
    for k in 1..=6 {
        text.push_str(&format!(",eig{k}_re,eig{k}_im"));
    }
    text.push('\n');
    let (mut t, mut lmax) = (Vec::new(), Vec::new());
    while let Some(row) = source.next_row() {
        let Row { t: time, state, origin } = row?;
        let r = at_state(&params, &state, None).map_err(|e| origin.message(&name, time, &e))?;
        let mut buf = zmij::Buffer::new();
        text.push_str(buf.format(time));
        text.push(',');
        text.push_str(buf.format(r.eigenvalues[0].0));
        for (re, im) in &r.eigenvalues {
            text.push(',');
            text.push_str(buf.format(*re));
            text.push(',');
            text.push_str(buf.format(*im));
        }
        text.push('\n');
        t.push(time);
        lmax.push(r.eigenvalues[0].0);
    }
    write_out(args, &text)?;
    if let Some(path) = &args.plot {
        let panel = crate::plot::Panel { y_desc: "largest real part of eig(A) (1/s)".into(), series: vec![("lambda_max".into(), lmax)] };
        let title = "Open-loop growth rate of the force-driven robot (MODEL.md section 13)";
        crate::plot::write(path, &crate::plot::panels_svg(title, &t, &[panel])?)?;
    }
    Ok(())
}

fn write_out(args: &LinearizeArgs, text: &str) -> Result<(), String> {
    match &args.output {
        Some(path) => rps3_atomic::write(path, text).map_err(|e| format!("{}: cannot write: {e}", path.display())),
        None => std::io::stdout().lock().write_all(text.as_bytes()).map_err(|e| format!("standard output: cannot write: {e}")),
    }
}
