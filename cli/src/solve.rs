//! `rpsgen solve`: inverse dynamics along a trajectory, streamed to CSV.

use std::io::{self, Write};
use std::path::PathBuf;

use rps3_model::{DesignOutput, EvalError, Group, InverseOutput, OutputDef, Params, State};

use rps3_atomic::AtomicFile;
use rayon::prelude::*;
use rps3_generated::batch::{BatchError, Parallel};

use crate::input::InputArgs;
use crate::trajectory::{Row, Source};

/// The output header; the first 13 columns are fixed by the CLI contract.
/// The output groups of a run and their columns (the registry's rows, in its order).
pub struct Selection {
    pub groups: Vec<Group>,
    pub columns: Vec<&'static OutputDef>,
}

impl Selection {
    /// Parses `--outputs`: a comma-separated list of `motion`, `reactions`, `hydraulics`,
    /// `all` (every group the parameter set allows: hydraulics only with a `[hydraulics]`
    /// table). `params_name` names the parameter file in the error for a missing table.
    pub fn parse(text: &str, params: &Params, params_name: &str) -> Result<Selection, String> {
        let mut groups = Vec::new();
        for word in text.split(',').map(str::trim) {
            match word {
                "all" => {
                    groups.extend([Group::Motion, Group::Reactions]);
                    if params.hydraulics().is_some() {
                        groups.push(Group::Hydraulics);
                    }
                }
                _ => groups.push(Group::from_name(word).ok_or_else(|| {
                    let names: Vec<&str> = Group::ALL.iter().map(|g| g.name()).collect();
                    format!(
                        "--outputs {text}: unknown group {word:?}: expected a comma-separated list of {}, all",
                        names.join(", ")
                    )
                })?),
            }
        }
        if groups.contains(&Group::Hydraulics) && params.hydraulics().is_none() {
            return Err(format!(
                "--outputs {text}: the hydraulic quantities need a [hydraulics] table in {params_name} \
                 (bore_diameter, rod_diameter in m; optional return_pressure, supply_pressure in Pa; MODEL.md section 12)"
            ));
        }
        let groups: Vec<Group> = Group::ALL.into_iter().filter(|g| groups.contains(g)).collect();
        let supply = params.hydraulics().is_some_and(|h| h.supply_pressure.is_some());
        let columns = rps3_model::outputs_of(&groups).filter(|o| supply || !o.needs_supply_pressure).collect();
        Ok(Selection { groups, columns })
    }

    /// Whether the run needs the design kernel (joint reactions, hydraulics).
    fn design(&self) -> bool {
        self.groups.iter().any(|g| *g != Group::Motion)
    }

    fn header(&self) -> String {
        std::iter::once("t").chain(self.columns.iter().map(|o| o.name)).collect::<Vec<_>>().join(",")
    }

    /// The plot's panels for these groups, and the values one row contributes to them.
    fn panels(&self) -> Vec<(Group, String, [String; 3])> {
        self.groups
            .iter()
            .map(|g| match g {
                Group::Motion => (*g, "driving force (N)".into(), [1, 2, 3].map(|i| format!("F{i} (leg {i})"))),
                Group::Reactions => {
                    (*g, "spherical joint load |f_S| (N)".into(), [1, 2, 3].map(|i| format!("|f_S{i}| (leg {i})")))
                }
                Group::Hydraulics => (*g, "load pressure (MPa)".into(), [1, 2, 3].map(|i| format!("p{i} (cylinder {i})"))),
            })
            .collect()
    }
}

/// The values one state contributes to the plot's panel of `group`.
fn plot_values(group: Group, d: &DesignOutput) -> [f64; 3] {
    match group {
        Group::Motion => d.motion.force,
        Group::Reactions => d.reactions.f_s.map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()),
        Group::Hydraulics => d.hydraulics.pressure.map(|p| p / 1e6),
    }
}

#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Output CSV; default: standard output.
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Also draw the outputs against time into this SVG file: one panel per group.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Output groups, comma-separated: motion (the default), reactions (joint reactions,
    /// MODEL.md section 11), hydraulics (needs a [hydraulics] table, section 12), all.
    #[arg(long, value_name = "GROUPS", default_value = "motion")]
    pub outputs: String,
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
    /// The outputs of one state: the motion outputs only, or (`design`) every design output.
    fn eval(self, p: &Params, s: &State, design: bool) -> Result<DesignOutput, EvalError> {
        match (self, design) {
            (Engine::Generated, true) => rps3_generated::design_outputs(p, s),
            (Engine::Reference, true) => rps3_reference::design_outputs(p, s),
            (Engine::Generated, false) => {
                rps3_generated::inverse_dynamics(p, s).map(|motion| DesignOutput { motion, ..Default::default() })
            }
            (Engine::Reference, false) => {
                rps3_reference::inverse_dynamics(p, s).map(|motion| DesignOutput { motion, ..Default::default() })
            }
        }
    }
}

/// Rows per chunk of the pipeline: large enough to amortise the hand-over between threads,
/// small enough that memory stays constant (a few hundred kB per chunk in flight).
const CHUNK_ROWS: usize = 4096;

/// Rows formatted per task of the thread pool.
const FORMAT_ROWS: usize = 1024;

/// A parsed chunk, or the error that ended the input (after the rows before it).
type Parsed = Result<Vec<Row>, String>;
/// A formatted chunk: CSV bytes and the plot's points (t, three values per panel).
type Formatted = Result<(Vec<u8>, Vec<(f64, Vec<[f64; 3]>)>), String>;

/// Solves the trajectory in a three-stage pipeline, each stage on its own thread: parse
/// (the reader), evaluate and format, write. Chunks travel through bounded channels, so
/// memory does not grow with the number of rows; the first error in row order ends the run
/// and the output file is then discarded.
pub fn run(args: &SolveArgs) -> Result<(), String> {
    let engine = args.engine;
    let params = args.input.load_params()?;
    let selection = Selection::parse(&args.outputs, &params, &args.input.params_name())?;
    let (source, name) = args.input.open_source(&params)?;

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
    let want_plot = args.plot.is_some();
    let mut plot = Vec::new();

    sink.write_all(selection.header().as_bytes()).and_then(|_| sink.write_all(b"\n")).map_err(write_err)?;
    std::thread::scope(|scope| -> Result<(), String> {
        let (parsed_tx, parsed_rx) = std::sync::mpsc::sync_channel::<Parsed>(2);
        let (formatted_tx, formatted_rx) = std::sync::mpsc::sync_channel::<Formatted>(2);
        scope.spawn(move || read_chunks(source, parsed_tx));
        let (params, name, selection) = (&params, &name, &selection);
        scope.spawn(move || {
            for chunk in parsed_rx {
                let done = chunk.is_err();
                let formatted = chunk.and_then(|rows| solve_chunk(engine, params, name, &rows, selection, want_plot));
                let failed = formatted.is_err();
                if formatted_tx.send(formatted).is_err() || done || failed {
                    break;
                }
            }
        });
        // Dropping the receiver on an error makes the other stages stop at their next send.
        for chunk in formatted_rx {
            let (bytes, points) = chunk?;
            sink.write_all(&bytes).map_err(write_err)?;
            plot.extend(points);
        }
        Ok(())
    })?;
    sink.flush().map_err(write_err)?;
    if let Some(f) = file {
        f.commit().map_err(write_err)?;
    }
    if let Some(path) = &args.plot {
        let title = match args.input.paper {
            false => format!("3-RPS driving forces along {name}"),
            true => "3-RPS driving forces, paper trajectory (Table 3)".to_string(),
        };
        let (t, values): (Vec<f64>, Vec<Vec<[f64; 3]>>) = plot.into_iter().unzip();
        let panels: Vec<crate::plot::Panel> = selection
            .panels()
            .into_iter()
            .enumerate()
            .map(|(k, (_, y_desc, labels))| crate::plot::Panel {
                y_desc,
                series: labels
                    .into_iter()
                    .enumerate()
                    .map(|(i, label)| (label, values.iter().map(|v| v[k][i]).collect()))
                    .collect(),
            })
            .collect();
        crate::plot::write(path, &crate::plot::panels_svg(&title, &t, &panels)?)?;
    }
    Ok(())
}

/// The reader stage: parses rows into chunks until the end or the first error.
fn read_chunks(mut source: Source, tx: std::sync::mpsc::SyncSender<Parsed>) {
    let mut rows = Vec::with_capacity(CHUNK_ROWS);
    while let Some(row) = source.next_row() {
        match row {
            Ok(row) => rows.push(row),
            Err(e) => {
                // The rows before the bad one go first, so that an earlier error wins.
                let _ = tx.send(Ok(std::mem::take(&mut rows)));
                let _ = tx.send(Err(e));
                return;
            }
        }
        if rows.len() == CHUNK_ROWS && tx.send(Ok(std::mem::replace(&mut rows, Vec::with_capacity(CHUNK_ROWS)))).is_err() {
            return;
        }
    }
    let _ = tx.send(Ok(rows));
}

/// The middle stage: evaluates a chunk (the generated engine's motion outputs in one batch;
/// the design outputs state by state) and formats it.
fn solve_chunk(engine: Engine, p: &Params, name: &str, rows: &[Row], selection: &Selection, want_plot: bool) -> Formatted {
    let origin = |row: &Row, e: EvalError| row.origin.message(name, row.t, &e);
    let mut outputs = vec![DesignOutput::default(); rows.len()];
    match (engine, selection.design()) {
        (Engine::Generated, false) => {
            let states: Vec<State> = rows.iter().map(|r| r.state).collect();
            let mut motion = vec![InverseOutput::default(); rows.len()];
            // This stage already runs beside the reader, so the batch stays on this thread.
            rps3_generated::batch::inverse_dynamics_batch_with(p, &states, &mut motion, Parallel::Never)
                .map_err(|e| match e {
                    BatchError::Row { index, error } => origin(&rows[index], error),
                    other => other.to_string(),
                })?;
            for (o, m) in outputs.iter_mut().zip(motion) {
                o.motion = m;
            }
        }
        (_, design) => {
            for (row, out) in rows.iter().zip(&mut outputs) {
                *out = engine.eval(p, &row.state, design).map_err(|e| origin(row, e))?;
            }
        }
    }
    // Printing the floats is the most expensive step of the pipeline: it is split over the
    // thread pool (the reader runs beside it), in order.
    let pieces: Vec<Vec<u8>> = rows
        .par_chunks(FORMAT_ROWS)
        .zip(outputs.par_chunks(FORMAT_ROWS))
        .map(|(rows, outputs)| {
            let mut bytes = Vec::with_capacity(rows.len() * 20 * (selection.columns.len() + 1));
            for (row, out) in rows.iter().zip(outputs) {
                format_row(&mut bytes, row.t, out, &selection.columns);
            }
            bytes
        })
        .collect();
    let bytes = pieces.concat();
    let points = if want_plot {
        let groups: Vec<Group> = selection.panels().into_iter().map(|(g, _, _)| g).collect();
        rows.iter().zip(&outputs).map(|(r, o)| (r.t, groups.iter().map(|g| plot_values(*g, o)).collect())).collect()
    } else {
        Vec::new()
    };
    Ok((bytes, points))
}

/// One CSV row: `t`, then the selected registry outputs.
fn format_row(line: &mut Vec<u8>, t: f64, o: &DesignOutput, columns: &[&OutputDef]) {
    let mut buf = zmij::Buffer::new();
    let values = o.to_array();
    line.extend_from_slice(buf.format(t).as_bytes());
    for def in columns {
        line.push(b',');
        line.extend_from_slice(buf.format(def.of(&values)).as_bytes());
    }
    line.push(b'\n');
}
