//! Writes an N-row trajectory CSV of the paper's motion (t = k * 1e-4 s), the input of
//! bench/solve_throughput.sh: `cargo run --release -p rps3-bench --example trajectory_csv -- N FILE`.
//! Written to FILE.tmp and renamed, so a failed run leaves no half-written file.

use std::io::{BufWriter, Write};
use std::process::exit;

use rps3_model::{paper_state, STATE_NAMES};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (n, path) = match (args.get(1).map(|s| s.parse::<usize>()), args.get(2)) {
        (Some(Ok(n)), Some(p)) if args.len() == 3 => (n, p.clone()),
        _ => {
            eprintln!("usage: trajectory_csv N FILE");
            exit(2)
        }
    };
    let result = (|| -> std::io::Result<()> {
        let mut w = BufWriter::new(rps3_atomic::AtomicFile::create(std::path::Path::new(&path))?);
        writeln!(w, "t,{}", STATE_NAMES.join(","))?;
        for k in 0..n {
            let t = k as f64 * 1e-4;
            let s = paper_state(t).to_array();
            write!(w, "{t:?}")?;
            for v in s {
                write!(w, ",{v:?}")?;
            }
            writeln!(w)?;
        }
        w.into_inner().map_err(|e| e.into_error())?.commit()
    })();
    if let Err(e) = result {
        eprintln!("error: {path}: {e}");
        exit(1);
    }
}
