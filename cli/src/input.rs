//! Where the motion comes from, for `rpsgen solve` and `rpsgen report`: the robot, and a
//! trajectory CSV, a motion file or the paper's trajectory.

use std::path::PathBuf;

use rps3_model::Params;

use rps3_model::motion::Motion;
use crate::spline::Derive;
use crate::trajectory::{CsvFormat, Origin, Row, Source};

/// The default time step of sampled motion (s).
pub const DEFAULT_DT: f64 = 0.01;

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["trajectory", "paper", "motion"])))]
pub struct InputArgs {
    /// Robot parameter file (.toml or .json); default: the paper's robot.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Trajectory CSV with columns t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd (any
    /// order); with --derive, t,z,beta,gamma are enough.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Use the paper's trajectory: z = 0.516 m, beta = 0.03 sin t, gamma = 0.03 cos t.
    #[arg(long)]
    pub paper: bool,
    /// A motion file (TOML) of waypoints joined by rest-to-rest moves (see README.md).
    #[arg(long, value_name = "FILE.toml")]
    pub motion: Option<PathBuf>,
    /// Take the velocities and accelerations of a positions-only trajectory from an
    /// interpolating spline through z, beta, gamma against t.
    #[arg(long, value_enum, value_name = "SPLINE", requires = "trajectory")]
    pub derive: Option<Derive>,
    /// The character between the cells of the trajectory CSV (e.g. ';').
    #[arg(long, value_name = "CHAR", default_value_t = ',', requires = "trajectory")]
    pub delimiter: char,
    /// Numbers in the trajectory CSV use a decimal comma (0,516); needs --delimiter.
    #[arg(long, requires = "trajectory")]
    pub decimal_comma: bool,
    /// End time of the paper trajectory (s).
    #[arg(long, value_name = "S", default_value_t = 20.0, requires = "paper")]
    pub t_end: f64,
    /// Time step of the paper trajectory or of the motion's samples (s); default 0.01, or the
    /// motion file's `dt`.
    #[arg(long, value_name = "S")]
    pub dt: Option<f64>,
}

impl InputArgs {
    /// The robot: `--params`, or the embedded paper robot.
    pub fn load_params(&self) -> Result<Params, String> {
        match &self.params {
            Some(path) => Params::load(path).map_err(|e| e.to_string()),
            None => Ok(Params::paper()),
        }
    }

    /// How messages name the robot's parameters.
    pub fn params_name(&self) -> String {
        self.params
            .as_ref()
            .map_or("the embedded paper robot's parameters (give --params FILE)".into(), |p| p.display().to_string())
    }

    /// The rows to solve and the name that labels them in messages.
    pub fn open_source(&self, params: &Params) -> Result<(Source, String), String> {
        if self.dt.is_some() && self.trajectory.is_some() {
            return Err("--dt samples the paper trajectory or a motion file; a trajectory CSV has its own rows".into());
        }
        if let Some(path) = &self.trajectory {
            let format = CsvFormat::new(self.delimiter, self.decimal_comma)?;
            let source = match self.derive {
                Some(kind) => Source::csv_derived(path, format, kind)?,
                None => Source::csv(path, format)?,
            };
            return Ok((source, path.display().to_string()));
        }
        if let Some(path) = &self.motion {
            let motion = Motion::load(path)?;
            return Ok((motion_source(&motion, params, self.dt)?, motion.name));
        }
        Ok((Source::paper(self.t_end, self.dt.unwrap_or(DEFAULT_DT))?, String::new()))
    }
}

/// The samples of a motion. Its waypoints are checked against the workspace first, so that
/// a waypoint outside it is named as such (every sample is checked by the engine anyway).
pub fn motion_source(motion: &Motion, params: &Params, dt: Option<f64>) -> Result<Source, String> {
    let flat = params.to_array();
    for (i, (t, q)) in motion.waypoints.iter().enumerate() {
        let kin = rps3_model::home_pose(&flat, q);
        params
            .workspace()
            .check(q, &kin.leg_len, kin.det_ja)
            .map_err(|e| format!("{}: waypoint[{}] (t = {t} s) is outside the workspace: {e}", motion.name, i + 1))?;
    }
    let times = motion.sample_times(dt.or(motion.dt).unwrap_or(DEFAULT_DT))?;
    let rows: Vec<Row> =
        times.into_iter().map(|t| Row { t, state: motion.state(t), origin: Origin::MotionTime(t) }).collect();
    Ok(Source::Rows(rows.into_iter()))
}

