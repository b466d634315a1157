//! `rpsgen report`: the numbers of its tables equal the ones computed from `rpsgen solve`'s
//! CSV, every SVG it (and `solve --plot`, and docs/) holds is well-formed XML, and bad input
//! gets one clear error line and no file.

mod common;
use common::*;

use std::path::Path;

/// Every `data-key="K" data-value="V"` pair of the page.
fn data_values(html: &str) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("data-key=\"") {
        rest = &rest[i + 10..];
        let key = &rest[..rest.find('"').unwrap()];
        let j = rest.find("data-value=\"").unwrap();
        let v = &rest[j + 12..];
        out.push((key.to_string(), v[..v.find('"').unwrap()].parse().unwrap()));
    }
    out
}

/// Every inline `<svg>...</svg>` of the page.
fn svgs(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("<svg") {
        let end = rest[i..].find("</svg>").unwrap() + i + 6;
        out.push(&rest[i..end]);
        rest = &rest[end..];
    }
    out
}

const HYD: &str = "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\nreturn_pressure = 3e5\nsupply_pressure = 2.1e7\n";

#[test]
fn table_numbers_equal_the_ones_from_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let params = write(dir.path(), "hyd.toml", &rps3_model::PAPER_TOML.replacen("[limits]", &format!("{HYD}[limits]"), 1));
    let html_path = dir.path().join("report.html");
    let (ok, _, err) = rpsgen(&["report", "--paper", "--t-end", "8", "--params", &params, "--grid", "60", "--out", html_path.to_str().unwrap()]);
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(&html_path).unwrap();
    let (ok, csv, err) = rpsgen(&["solve", "--paper", "--t-end", "8", "--params", &params, "--outputs", "all"]);
    assert!(ok, "{err}");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let max_of = |f: &dyn Fn(&Vec<f64>) -> f64| rows.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let min_of = |f: &dyn Fn(&Vec<f64>) -> f64| rows.iter().map(f).fold(f64::INFINITY, f64::min);
    let norm = |r: &Vec<f64>, p: &str| ["x", "y", "z"].iter().map(|a| r[col(&format!("{p}{a}"))].powi(2)).sum::<f64>().sqrt();
    let p = rps3_model::Params::load(&params).unwrap();
    let (lmin, lmax) = (p.limits().leg_length[0], p.limits().leg_length[1]);
    let home = p.workspace().det_ja_home;
    let values = data_values(&html);
    let mut checked = 0;
    for (key, got) in &values {
        let (name, what) = key.split_once('.').unwrap();
        let want = match (name, what) {
            (_, "push") | (_, "max") if !name.starts_with('f') && !name.starts_with('n') => max_of(&|r| r[col(name)]),
            (_, "min") if name != "det_ja_ratio" => min_of(&|r| r[col(name)]),
            (_, "max_abs") => max_of(&|r| r[col(name)].abs()),
            (_, "to_min") => min_of(&|r| r[col(name)] - lmin),
            (_, "to_max") => min_of(&|r| lmax - r[col(name)]),
            ("det_ja_ratio", "min") => min_of(&|r| r[col("detJA")] / home),
            ("map", _) => continue,
            (_, "max") => max_of(&|r| norm(r, name)),
            other => panic!("unknown key {other:?}"),
        };
        // Same engine, same arithmetic: equal to rounding of the norms only.
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-9), "{key}: report {got}, CSV {want}");
        checked += 1;
    }
    assert_eq!(checked, 3 * 12 + 1, "{values:?}");
    for (i, svg) in svgs(&html).iter().enumerate() {
        roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("svg {i} of the report: {e}"));
    }
    assert_eq!(svgs(&html).len(), 5, "forces, legs, hydraulics, joints, the map");
    // Self-contained: no scripts, nothing fetched (the only URLs are SVG namespaces).
    assert!(!html.contains("<script") && !html.contains("src=") && !html.contains("href="));
    assert!(html.contains("rpsgen 0.") && html.contains("report --paper --t-end 8"));
}

#[test]
fn every_svg_the_project_writes_or_commits_is_well_formed() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("p.svg");
    let (ok, _, err) = rpsgen(&["solve", "--paper", "--t-end", "2", "--outputs", "motion,reactions", "--plot", plot.to_str().unwrap()]);
    assert!(ok, "{err}");
    let mut files = vec![plot];
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs");
    for e in std::fs::read_dir(&docs).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            files.push(p);
        }
    }
    assert!(files.len() >= 3, "{files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", f.display()));
    }
}

#[test]
fn bad_input_gets_one_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    let o = out.to_str().unwrap();
    let low = write(dir.path(), "low.toml", "[[waypoint]]\nt = 0.0\nz = 0.30\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 1.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n");
    let cases: [(Vec<&str>, &str); 5] = [
        (vec!["report", "--paper", "--grid", "1", "--out", o], "--grid 1: expected a number of cells from 2 to 2000"),
        (vec!["report", "--paper", "--z", "nan", "--out", o], "--z NaN: expected a finite height"),
        (vec!["report", "--motion", &low, "--out", o], "waypoint[1] (t = 0 s) is outside the workspace"),
        (vec!["report", "--trajectory", "/nonexistent.csv", "--out", o], "/nonexistent.csv: cannot read the trajectory"),
        (vec!["report", "--paper", "--out", "/nonexistent/dir/r.html"], "/nonexistent/dir/r.html: cannot write the report"),
    ];
    for (args, want) in cases {
        let (ok, _, err) = rpsgen(&args);
        assert!(!ok && err.lines().count() == 1 && err.contains(want), "{args:?}: {err}");
        assert!(!out.exists());
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}
