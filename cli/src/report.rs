//! `rpsgen report`: one self-contained HTML page a designer reads. The peak loads per
//! cylinder and joint, the margins to the workspace limits, plots, and a workspace map, all
//! computed by the engines `rpsgen solve` uses (the generated kernels), nothing else.

use std::fmt::Write as _;
use std::path::PathBuf;

use rps3_model::{DesignOutput, Params, State};

use crate::input::InputArgs;
use crate::plot::{panels_svg, Panel};
use crate::trajectory::Row;

#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Height (m) of the workspace map; default: the motion's mean z.
    #[arg(long, value_name = "Z")]
    pub z: Option<f64>,
    /// Cells per side of the workspace map's (beta, gamma) grid.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub grid: usize,
    /// The HTML file to write.
    #[arg(long, value_name = "FILE.html")]
    pub out: PathBuf,
}

/// One evaluated row of the motion.
pub struct Sample {
    pub t: f64,
    pub state: State,
    pub out: DesignOutput,
}

/// Reads and evaluates every row of the motion (the design outputs of the generated engine);
/// the first refused row stops it, with the message `rpsgen solve` gives.
pub fn evaluate(params: &Params, input: &InputArgs) -> Result<(String, Vec<Sample>), String> {
    let (mut source, name) = input.open_source(params)?;
    let mut rows: Vec<Row> = Vec::new();
    while let Some(row) = source.next_row() {
        rows.push(row?);
    }
    if rows.is_empty() {
        return Err(format!("{name}: no rows to report on"));
    }
    let samples = rows
        .iter()
        .map(|r| {
            rps3_generated::design_outputs(params, &r.state)
                .map(|out| Sample { t: r.t, state: r.state, out })
                .map_err(|e| r.origin.message(&name, r.t, &e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((name, samples))
}

/// A peak: the value and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub value: f64,
    pub t: f64,
}

/// The largest `f` over the samples (NaN values are skipped).
fn peak(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Option<Peak> {
    samples.iter().map(|s| Peak { value: f(s), t: s.t }).filter(|p| !p.value.is_nan()).fold(None, |best, p| match best {
        Some(b) if b.value >= p.value => Some(b),
        _ => Some(p),
    })
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Every number of the report's tables, by key (`F1.push`, `fS2.max`, ...): the value and
/// the time it occurs. The HTML carries them as `data-key`/`data-value` attributes, so a test
/// can compare them with `rpsgen solve`'s CSV.
pub fn table_values(params: &Params, samples: &[Sample]) -> Vec<(String, Peak)> {
    let mut v = Vec::new();
    let mut push = |key: String, p: Option<Peak>| {
        if let Some(p) = p {
            v.push((key, p));
        }
    };
    let hyd = params.hydraulics();
    let supply = hyd.is_some_and(|h| h.supply_pressure.is_some());
    let l = params.limits();
    for i in 0..3 {
        let n = i + 1;
        push(format!("F{n}.push"), peak(samples, |s| s.out.motion.force[i]));
        push(format!("F{n}.min"), peak(samples, |s| -s.out.motion.force[i]).map(|p| Peak { value: -p.value, ..p }));
        push(format!("Ld{n}.max_abs"), peak(samples, |s| s.out.motion.leg_rate[i].abs()));
        let to_min = peak(samples, |s| -(s.out.motion.leg_len[i] - l.leg_length[0]));
        push(format!("L{n}.to_min"), to_min.map(|p| Peak { value: -p.value, ..p }));
        let to_max = peak(samples, |s| -(l.leg_length[1] - s.out.motion.leg_len[i]));
        push(format!("L{n}.to_max"), to_max.map(|p| Peak { value: -p.value, ..p }));
        if hyd.is_some() {
            push(format!("p{n}.max"), peak(samples, |s| s.out.hydraulics.pressure[i]));
            push(format!("Q{n}.max"), peak(samples, |s| s.out.hydraulics.flow[i]));
            push(format!("P{n}.max"), peak(samples, |s| s.out.hydraulics.power[i]));
        }
        if supply {
            let worst = peak(samples, |s| -s.out.hydraulics.margin[i]);
            push(format!("margin{n}.min"), worst.map(|p| Peak { value: -p.value, ..p }));
        }
        push(format!("fS{n}.max"), peak(samples, |s| norm(s.out.reactions.f_s[i])));
        push(format!("fR{n}.max"), peak(samples, |s| norm(s.out.reactions.f_r[i])));
        push(format!("nR{n}.max"), peak(samples, |s| norm(s.out.reactions.n_r[i])));
    }
    let home = params.workspace().det_ja_home;
    let ratio = peak(samples, |s| -(s.out.motion.det_ja / home));
    push("det_ja_ratio.min".into(), ratio.map(|p| Peak { value: -p.value, ..p }));
    v
}

/// The workspace map: a (beta, gamma) grid at height `z`, at rest.
pub struct WorkspaceMap {
    pub z: f64,
    pub beta: [f64; 2],
    pub gamma: [f64; 2],
    pub n: usize,
    /// det JA / det JA(home) per cell, row-major with beta along the rows' cells (i) and
    /// gamma across rows (j): `ratio[j * n + i]`.
    pub ratio: Vec<f64>,
    /// Whether the engines accept the cell's pose.
    pub inside: Vec<bool>,
    /// The largest |F_i| over the accepted cells at rest, and where: (force, beta, gamma).
    pub largest_force: Option<(f64, f64, f64)>,
}

/// Evaluates the workspace map through the batch API (`inverse_dynamics_each`: one verdict
/// per cell) and the raw kernel's det JA (branch-free, for the cells outside too).
pub fn workspace_map(params: &Params, z: f64, beta: [f64; 2], gamma: [f64; 2], n: usize) -> WorkspaceMap {
    let centre = |k: usize, r: [f64; 2]| r[0] + (r[1] - r[0]) * (k as f64 + 0.5) / n as f64;
    let states: Vec<State> = (0..n * n)
        .map(|c| State { q: [z, centre(c % n, beta), centre(c / n, gamma)], ..State::default() })
        .collect();
    let mut verdicts = vec![Ok(Default::default()); states.len()];
    rps3_generated::batch::inverse_dynamics_each(params, &states, &mut verdicts, rps3_generated::batch::Parallel::Auto)
        .expect("one verdict per state");
    let flat = params.to_array();
    let home = params.workspace().det_ja_home;
    let ratio = states
        .iter()
        .map(|s| {
            let mut out = [0.0; rps3_model::N_INVERSE_OUT];
            rps3_generated::inverse_kernel(&flat, &s.to_array(), &mut out);
            rps3_model::InverseOutput::from_array(&out).det_ja / home
        })
        .collect();
    let inside: Vec<bool> = verdicts.iter().map(|v| v.is_ok()).collect();
    let largest_force = verdicts
        .iter()
        .zip(&states)
        .filter_map(|(v, s)| v.as_ref().ok().map(|o| (o.force.iter().fold(0.0f64, |m, f| m.max(f.abs())), s.q[1], s.q[2])))
        .fold(None, |best: Option<(f64, f64, f64)>, c| match best {
            Some(b) if b.0 >= c.0 => Some(b),
            _ => Some(c),
        });
    WorkspaceMap { z, beta, gamma, n, ratio, inside, largest_force }
}

/// The map's extent: the limits' beta and gamma ranges where they are finite, else a square
/// around home wide enough to hold the motion and the edge of the workspace.
fn map_extent(params: &Params, samples: &[Sample]) -> ([f64; 2], [f64; 2]) {
    let l = params.limits();
    let reach = samples.iter().fold(0.0f64, |m, s| m.max(s.state.q[1].abs()).max(s.state.q[2].abs()));
    let half = (1.5 * reach).max(0.2);
    let range = |r: [f64; 2], home: f64| {
        if r[0].is_finite() && r[1].is_finite() {
            let pad = 0.1 * (r[1] - r[0]);
            [r[0] - pad, r[1] + pad]
        } else {
            [home - half, home + half]
        }
    };
    (range(l.beta, l.home[1]), range(l.gamma, l.home[2]))
}

/// A colour for a determinant ratio: blue (the home pose's 1 and above) through green and
/// yellow to red at the limit, grey below it and on the other branch (and NaN).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn colour(ratio: f64, limit: f64) -> (u8, u8, u8) {
    if !(ratio >= limit) {
        return (190, 190, 190);
    }
    let x = ((ratio - limit) / (1.0 - limit)).clamp(0.0, 1.0);
    let stops = [(0.0, (215, 48, 39)), (0.33, (253, 174, 97)), (0.66, (171, 217, 233)), (1.0, (49, 54, 149))];
    let k = stops.iter().rposition(|s| s.0 <= x).unwrap_or(0).min(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let f = (x - a.0) / (b.0 - a.0);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    (mix(a.1 .0, b.1 .0), mix(a.1 .1, b.1 .1), mix(a.1 .2, b.1 .2))
}

/// The map as SVG: cells (run-length merged per row, colours quantised), the outline of the
/// accepted region, the motion's (beta, gamma) path, axes.
fn map_svg(map: &WorkspaceMap, limit: f64, path: &[(f64, f64)]) -> String {
    let (size, left, top) = (560.0, 70.0, 20.0);
    let n = map.n;
    let cell = size / n as f64;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" role="img" aria-label="workspace map" shape-rendering="crispEdges">"#,
        w = size + left + 30.0,
        h = size + top + 60.0
    );
    let quant = |r: f64| if r >= limit { (((r - limit) / (1.0 - limit)).clamp(0.0, 1.0) * 32.0).round() as i32 } else { -1 };
    for j in 0..n {
        let y = top + size - (j + 1) as f64 * cell;
        let mut i = 0;
        while i < n {
            let q = quant(map.ratio[j * n + i]);
            let mut k = i + 1;
            while k < n && quant(map.ratio[j * n + k]) == q {
                k += 1;
            }
            let (r, g, b) = colour(map.ratio[j * n + i], limit);
            let _ = write!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="rgb({r},{g},{b})"/>"#,
                left + i as f64 * cell,
                y,
                (k - i) as f64 * cell + 0.3,
                cell + 0.3
            );
            i = k;
        }
    }
    // The outline: every cell edge between an accepted and a refused cell.
    let mut d = String::new();
    let at = |i: isize, j: isize| i >= 0 && j >= 0 && (i as usize) < n && (j as usize) < n && map.inside[j as usize * n + i as usize];
    for j in 0..n as isize {
        for i in 0..n as isize {
            if !at(i, j) {
                continue;
            }
            let (x0, y0) = (left + i as f64 * cell, top + size - (j + 1) as f64 * cell);
            if !at(i - 1, j) {
                let _ = write!(d, "M{x0:.2} {y0:.2}v{cell:.2}");
            }
            if !at(i + 1, j) {
                let _ = write!(d, "M{:.2} {y0:.2}v{cell:.2}", x0 + cell);
            }
            if !at(i, j + 1) {
                let _ = write!(d, "M{x0:.2} {y0:.2}h{cell:.2}");
            }
            if !at(i, j - 1) {
                let _ = write!(d, "M{x0:.2} {:.2}h{cell:.2}", y0 + cell);
            }
        }
    }
    let _ = write!(s, r#"<path d="{d}" fill="none" stroke="black" stroke-width="1.5"/>"#);
    let px = |b: f64| left + (b - map.beta[0]) / (map.beta[1] - map.beta[0]) * size;
    let py = |g: f64| top + size - (g - map.gamma[0]) / (map.gamma[1] - map.gamma[0]) * size;
    let pts: Vec<String> = path.iter().map(|(b, g)| format!("{:.2},{:.2}", px(*b), py(*g))).collect();
    let _ = write!(s, r#"<polyline points="{}" fill="none" stroke="white" stroke-width="2.5"/>"#, pts.join(" "));
    let _ = write!(s, r#"<polyline points="{}" fill="none" stroke="black" stroke-width="1"/>"#, pts.join(" "));
    let _ = write!(s, r#"<rect x="{left}" y="{top}" width="{size}" height="{size}" fill="none" stroke="black"/>"#);
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let (b, g) = (map.beta[0] + f * (map.beta[1] - map.beta[0]), map.gamma[0] + f * (map.gamma[1] - map.gamma[0]));
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{b:.3}</text><text x="{:.1}" y="{:.1}" font-size="12" text-anchor="end">{g:.3}</text>"#,
            px(b),
            top + size + 16.0,
            left - 6.0,
            py(g) + 4.0
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-size="14" text-anchor="middle">beta (rad)</text><text x="14" y="{:.1}" font-size="14" transform="rotate(-90 14 {:.1})" text-anchor="middle">gamma (rad)</text></svg>"#,
        left + size / 2.0,
        top + size + 40.0,
        top + size / 2.0,
        top + size / 2.0
    );
    s
}

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A number for people: 5 significant digits and the unit.
fn show(v: f64, unit: &str) -> String {
    if v == 0.0 {
        return format!("0 {unit}");
    }
    let digits = (4 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$} {unit}")
}

fn cell(key: &str, peak: Option<&Peak>, unit: &str) -> String {
    match peak {
        Some(p) => format!(
            r#"<td data-key="{key}" data-value="{:?}" data-t="{:?}">{} <span class="t">at t = {} s</span></td>"#,
            p.value,
            p.t,
            esc(&show(p.value, unit)),
            (p.t * 1e6).round() / 1e6
        ),
        None => "<td>-</td>".into(),
    }
}

/// Writes the report.
pub fn run(args: &ReportArgs, command: &str) -> Result<(), String> {
    if !(args.grid >= 2 && args.grid <= 2000) {
        return Err(format!("--grid {}: expected a number of cells from 2 to 2000", args.grid));
    }
    if let Some(z) = args.z {
        if !z.is_finite() {
            return Err(format!("--z {z}: expected a finite height (m)"));
        }
    }
    let params = args.input.load_params()?;
    let (name, samples) = evaluate(&params, &args.input)?;
    let label = args.input.params.as_ref().map_or("the embedded paper robot (params/paper.toml)".into(), |p| p.display().to_string());
    let html = render(&params, &label, &name, &samples, args, command)?;
    rps3_atomic::write(&args.out, html).map_err(|e| format!("{}: cannot write the report: {e}", args.out.display()))
}

fn render(params: &Params, params_name: &str, name: &str, samples: &[Sample], args: &ReportArgs, command: &str) -> Result<String, String> {
    let values = table_values(params, samples);
    let get = |k: &str| values.iter().find(|(key, _)| key == k).map(|(_, p)| p);
    let l = params.limits();
    let f = params.get();
    let motion_name = if args.input.paper { "the paper trajectory (Table 3)".to_string() } else { name.to_string() };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rpsgen report: {}</title><style>{}</style></head><body>",
        esc(&motion_name),
        CSS
    );
    let _ = write!(h, "<h1>3-RPS design report</h1><p class=\"sub\">{} on {}</p>", esc(&motion_name), esc(params_name));
    // The robot.
    let _ = write!(h, "<h2>The robot</h2><table><tr><th>parameters</th><td>{}</td></tr>", esc(params_name));
    let _ = write!(h, "<tr><th>platform mass</th><td>{}</td></tr>", esc(&show(f.platform.mass, "kg")));
    let _ = write!(h, "<tr><th>cylinder / piston mass</th><td>{} / {}</td></tr>", esc(&show(f.cylinder.mass, "kg")), esc(&show(f.piston.mass, "kg")));
    let _ = write!(h, "<tr><th>leg length limits</th><td>{} to {}</td></tr>", esc(&show(l.leg_length[0], "m")), esc(&show(l.leg_length[1], "m")));
    for (k, (coord, r, unit)) in [("z", l.z, "m"), ("beta", l.beta, "rad"), ("gamma", l.gamma, "rad")].into_iter().enumerate() {
        let range = if r[0].is_finite() || r[1].is_finite() { format!("{} to {} {unit}", r[0], r[1]) } else { "none".into() };
        let _ = write!(h, "<tr><th>{coord} range (home {})</th><td>{}</td></tr>", l.home[k], esc(&range));
    }
    let _ = write!(h, "<tr><th>det JA / det JA(home) at least</th><td>{}</td></tr>", l.det_ja_ratio);
    if let Some(hy) = params.hydraulics() {
        let _ = write!(
            h,
            "<tr><th>cylinders</th><td>bore {}, rod {}, return {}{}</td></tr>",
            esc(&show(hy.bore_diameter, "m")),
            esc(&show(hy.rod_diameter, "m")),
            esc(&show(hy.return_pressure, "Pa")),
            hy.supply_pressure.map_or(String::new(), |p| format!(", supply {}", esc(&show(p, "Pa"))))
        );
    }
    let _ = write!(h, "<tr><th>motion</th><td>{} states, t = {} to {} s</td></tr></table>", samples.len(), samples[0].t, samples[samples.len() - 1].t);
    // Per cylinder.
    let _ = write!(h, "<h2>Per cylinder</h2><table class=\"num\"><tr><th></th><th>cylinder 1</th><th>cylinder 2</th><th>cylinder 3</th></tr>");
    let mut rows: Vec<(&str, &str, &str)> = vec![
        ("peak push force", "F{}.push", "N"),
        ("smallest force (negative: pull)", "F{}.min", "N"),
        ("peak |leg speed|", "Ld{}.max_abs", "m/s"),
        ("closest to the shortest stroke", "L{}.to_min", "m"),
        ("closest to the longest stroke", "L{}.to_max", "m"),
    ];
    if params.hydraulics().is_some() {
        rows.extend([("peak load pressure", "p{}.max", "Pa"), ("peak flow", "Q{}.max", "m³/s"), ("peak power", "P{}.max", "W")]);
        if params.hydraulics().is_some_and(|hy| hy.supply_pressure.is_some()) {
            rows.push(("worst supply margin", "margin{}.min", "Pa"));
        }
    }
    rows.extend([
        ("largest spherical-joint load |f_S|", "fS{}.max", "N"),
        ("largest revolute-joint force |f_R|", "fR{}.max", "N"),
        ("largest revolute-joint moment |n_R|", "nR{}.max", "N·m"),
    ]);
    for (label, pattern, unit) in rows {
        let _ = write!(h, "<tr><th>{}</th>", esc(label));
        for i in 1..=3 {
            let key = pattern.replace("{}", &i.to_string());
            h.push_str(&cell(&key, get(&key), unit));
        }
        h.push_str("</tr>");
    }
    let _ = write!(h, "</table><p>Smallest det JA / det JA(home) over the motion (limit {}): ", l.det_ja_ratio);
    if let Some(p) = get("det_ja_ratio.min") {
        let _ = write!(h, r#"<b data-key="det_ja_ratio.min" data-value="{:?}" data-t="{:?}">{:.4}</b> at t = {} s.</p>"#, p.value, p.t, p.value, (p.t * 1e6).round() / 1e6);
    }
    let _ = write!(h, "<p class=\"note\">F includes the inertia and weight of the legs' own cylinders and pistons: a hydraulic model must not add them again.</p>");
    // Plots.
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let series3 = |label: &str, f: &dyn Fn(&Sample, usize) -> f64| -> Vec<(String, Vec<f64>)> {
        (0..3).map(|i| (label.replace("{}", &(i + 1).to_string()), samples.iter().map(|s| f(s, i)).collect())).collect()
    };
    let mut figures: Vec<(&str, Vec<Panel>)> = vec![
        ("Driving forces", vec![Panel { y_desc: "driving force (N)".into(), series: series3("F{}", &|s, i| s.out.motion.force[i]) }]),
        (
            "Leg lengths and speeds",
            vec![
                Panel { y_desc: "leg length (m)".into(), series: series3("L{}", &|s, i| s.out.motion.leg_len[i]) },
                Panel { y_desc: "leg speed (m/s)".into(), series: series3("Ld{}", &|s, i| s.out.motion.leg_rate[i]) },
            ],
        ),
    ];
    if params.hydraulics().is_some() {
        figures.push((
            "Power and pressure",
            vec![
                Panel { y_desc: "mechanical power (W)".into(), series: series3("P{}", &|s, i| s.out.hydraulics.power[i]) },
                Panel { y_desc: "load pressure (MPa)".into(), series: series3("p{}", &|s, i| s.out.hydraulics.pressure[i] / 1e6) },
            ],
        ));
    }
    figures.push((
        "Joint loads",
        vec![
            Panel { y_desc: "spherical joint |f_S| (N)".into(), series: series3("|f_S{}|", &|s, i| norm(s.out.reactions.f_s[i])) },
            Panel { y_desc: "revolute joint |f_R| (N)".into(), series: series3("|f_R{}|", &|s, i| norm(s.out.reactions.f_r[i])) },
        ],
    ));
    for (title, panels) in &figures {
        let svg = panels_svg(title, &t, panels)?;
        let _ = write!(h, "<h2>{}</h2><div class=\"fig\">{svg}</div>", esc(title));
    }
    // The workspace map.
    let z = args.z.unwrap_or_else(|| samples.iter().map(|s| s.state.q[0]).sum::<f64>() / samples.len() as f64);
    let (beta, gamma) = map_extent(params, samples);
    let map = workspace_map(params, z, beta, gamma, args.grid);
    let path: Vec<(f64, f64)> = samples.iter().map(|s| (s.state.q[1], s.state.q[2])).collect();
    let _ = write!(
        h,
        "<h2>Workspace map at z = {z:.4} m</h2><p>det JA / det JA(home) over (beta, gamma) at rest, {n} x {n} cells: from blue (as at home) to red (at the limit {lim}); grey: refused (below the limit, or another limit: leg lengths, coordinate ranges). The black line encloses the poses every engine accepts; the white line is the motion's path.</p><div class=\"fig\">{}</div>",
        map_svg(&map, l.det_ja_ratio, &path),
        n = args.grid,
        lim = l.det_ja_ratio
    );
    let accepted = map.inside.iter().filter(|b| **b).count();
    match map.largest_force {
        Some((force, b, g)) => {
            let _ = write!(
                h,
                r#"<p>{accepted} of {} cells accepted. Largest static force over them: <b data-key="map.largest_force" data-value="{force:?}">{}</b> at beta = {b:.4}, gamma = {g:.4} rad.</p>"#,
                map.inside.len(),
                esc(&show(force, "N"))
            );
        }
        None => {
            let _ = write!(h, "<p>No cell of the map lies inside the workspace at this height.</p>");
        }
    }
    let _ = write!(
        h,
        "<footer>rpsgen {} &middot; <code>{}</code></footer></body></html>\n",
        env!("CARGO_PKG_VERSION"),
        esc(command)
    );
    Ok(h)
}

const CSS: &str = "body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222;padding:0 1em}\
h1{margin-bottom:0}.sub{color:#555;margin-top:.3em}table{border-collapse:collapse;margin:.6em 0}\
th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left}table.num td{text-align:right}\
.t{color:#777;font-size:.85em}.fig svg{max-width:100%;height:auto}.note{color:#444;font-style:italic}\
footer{margin-top:2em;color:#666;font-size:.85em}";
