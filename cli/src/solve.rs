//! `rpsgen solve`: inverse dynamics along a trajectory, streamed to CSV.

use std::io::{self, Write};
use std::path::PathBuf;

use rps3_model::{EvalError, InverseOutput, Params, State};

use crate::atomic::AtomicFile;
use crate::trajectory::{Origin, Source};

/// The output header; the first 13 columns are fixed by the CLI contract.
pub const HEADER: &str = "t,F1,F2,F3,L1,L2,L3,Ld1,Ld2,Ld3,x,y,detJA,Ldd1,Ldd2,Ldd3,xd,yd";

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("motion").required(true).args(["trajectory", "paper"])))]
pub struct SolveArgs {
    /// Robot parameter file (.toml or .json); default: the paper's robot.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Trajectory CSV with columns t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd (any order).
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Use the paper's trajectory: z = 0.516 m, beta = 0.03 sin t, gamma = 0.03 cos t.
    #[arg(long)]
    pub paper: bool,
    /// End time of the paper trajectory (s).
    #[arg(long, value_name = "S", default_value_t = 20.0, requires = "paper")]
    pub t_end: f64,
    /// Time step of the paper trajectory (s).
    #[arg(long, value_name = "S", default_value_t = 0.01, requires = "paper")]
    pub dt: f64,
    /// Output CSV; default: standard output.
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Also draw the forces against time into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Which implementation evaluates the states: the generated kernels or the reference solver.
    #[arg(long, value_enum, default_value_t = Engine::Generated)]
    pub engine: Engine,
}

/// Which implementation evaluates the states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// The flat generated kernels (rps3-generated).
    Generated,
    /// The reference solver (rps3-reference), straight from MODEL.md with nalgebra.
    Reference,
}

impl Engine {
    fn eval(self, p: &Params, s: &State) -> Result<InverseOutput, EvalError> {
        match self {
            Engine::Generated => rps3_generated::inverse_dynamics(p, s),
            Engine::Reference => rps3_reference::inverse_dynamics(p, s),
        }
    }
}

pub fn run(args: &SolveArgs) -> Result<(), String> {
    let engine = args.engine;
    let params = match &args.params {
        Some(path) => Params::load(path).map_err(|e| e.to_string())?,
        None => Params::paper(),
    };
    let (mut source, name) = match &args.trajectory {
        Some(path) => (Source::csv(path)?, path.display().to_string()),
        None => (Source::paper(args.t_end, args.dt)?, String::new()),
    };

    let mut file = match &args.output {
        Some(path) => Some(
            AtomicFile::create(path).map_err(|e| format!("{}: cannot create: {e}", path.display()))?,
        ),
        None => None,
    };
    let mut stdout = io::BufWriter::with_capacity(1 << 16, io::stdout().lock());
    let sink: &mut dyn Write = match &mut file {
        Some(f) => f,
        None => &mut stdout,
    };
    let out_name = args.output.as_ref().map_or("standard output".into(), |p| p.display().to_string());
    let write_err = |e: io::Error| format!("{out_name}: cannot write: {e}");

    let mut plot_t = Vec::new();
    let mut plot_f = Vec::new();
    let mut line = Vec::with_capacity(512);
    sink.write_all(HEADER.as_bytes()).and_then(|_| sink.write_all(b"\n")).map_err(write_err)?;
    while let Some(row) = source.next_row() {
        let row = row?;
        let out = engine.eval(&params, &row.state).map_err(|e| match row.origin {
            Origin::Line(n) => format!("{name}:{n}: {e}"),
            Origin::PaperTime(t) => format!("paper trajectory at t = {t} s: {e}"),
        })?;
        line.clear();
        format_row(&mut line, row.t, &out);
        sink.write_all(&line).map_err(write_err)?;
        if args.plot.is_some() {
            plot_t.push(row.t);
            plot_f.push(out.force);
        }
    }
    sink.flush().map_err(write_err)?;
    if let Some(f) = file {
        f.commit().map_err(write_err)?;
    }
    if let Some(plot) = &args.plot {
        let title = match &args.trajectory {
            Some(_) => format!("3-RPS driving forces along {name}"),
            None => "3-RPS driving forces, paper trajectory (Table 3)".to_string(),
        };
        crate::plot::write(plot, &crate::plot::forces_svg(&title, &plot_t, &plot_f)?)?;
    }
    Ok(())
}

/// One CSV row, floats in the shortest form that round-trips exactly.
fn format_row(line: &mut Vec<u8>, t: f64, o: &InverseOutput) {
    let mut buf = ryu::Buffer::new();
    let values = [
        t, o.force[0], o.force[1], o.force[2], o.leg_len[0], o.leg_len[1], o.leg_len[2],
        o.leg_rate[0], o.leg_rate[1], o.leg_rate[2], o.x, o.y, o.det_ja, o.leg_acc[0],
        o.leg_acc[1], o.leg_acc[2], o.xd, o.yd,
    ];
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            line.push(b',');
        }
        line.extend_from_slice(buf.format(*v).as_bytes());
    }
    line.push(b'\n');
}
