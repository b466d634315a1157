//! The golden files are tied to the specification, not only to the solver that wrote them.
//! (That they are what the reference solver gives today is `generated_fresh.rs`.)

use rps3_tests::csv::Table;
use rps3_tests::golden_dir;

/// The golden paper trajectory holds the checkpoints of MODEL.md section 9 (those on its
/// 0.01 s grid: t = 0 and t = 2 s, rows 0 and 200), so the files are tied to the
/// specification, not only to the solver that wrote them.
#[test]
fn golden_trajectory_matches_the_model_checkpoints() {
    let t = Table::read(&golden_dir().join("paper_trajectory.csv")).unwrap();
    let col = |name: &str| t.header.iter().position(|h| h == name).unwrap();
    let c = rps3_model::testing::checkpoints();
    let mut on_grid = 0;
    for f in &c.forces {
        let row = (f.t * 100.0).round() as usize;
        if (row as f64 * 0.01 - f.t).abs() > 1e-12 {
            continue;
        }
        on_grid += 1;
        for (i, want) in f.force.iter().enumerate() {
            let got = t.rows[row][col(&format!("F{}", i + 1))];
            assert!(
                (got - want).abs() <= rps3_model::testing::CHECKPOINT_RTOL * want.abs(),
                "row {row}: F{} = {got}, MODEL.md {want}",
                i + 1
            );
        }
    }
    assert_eq!(on_grid, 2);
    let row0 = &t.rows[0];
    for (name, want) in [("L1", c.t0.leg_len[0]), ("L2", c.t0.leg_len[1]), ("x", c.t0.x), ("y", c.t0.y)] {
        assert!(
            (row0[col(name)] - want).abs() < rps3_model::testing::CHECKPOINT_LENGTH_ATOL,
            "t = 0: {name} = {}, MODEL.md {want}",
            row0[col(name)]
        );
    }
    assert_eq!(t.rows.len(), 2001);
    assert_eq!(t.rows[2000][0], 20.0);
}

/// The golden random states come from rps3_model's SplitMix64: its published first output,
/// and its range.
#[test]
fn the_generator_is_splitmix64() {
    use rps3_model::testing::SplitMix64;
    assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    let mut r = SplitMix64::new(7);
    for _ in 0..10_000 {
        let x = r.uniform(-0.06, 0.06);
        assert!((-0.06..0.06).contains(&x));
    }
}

/// tests/golden/paper_design.csv (the reference's design outputs: motion, joint reactions,
/// hydraulics) against the generated engine, 1e-9 relative to each column's largest value.
#[test]
fn generated_design_outputs_match_the_golden_file() {
    let t = rps3_tests::csv::Table::read(&golden_dir().join("paper_design.csv")).unwrap();
    let p = rps3_model::Params::load(rps3_tests::repo_root().join(rps3_tests::golden::DESIGN_PARAMS)).unwrap();
    assert_eq!(t.header.len(), 1 + rps3_model::OUTPUTS.len());
    for (c, def) in rps3_model::OUTPUTS.iter().enumerate() {
        assert_eq!(t.header[c + 1], def.name);
        // Relative to the largest value of the same group and unit (a column that is zero to
        // rounding, like the moment about a revolute axis, is compared at its group's scale).
        let scale = rps3_model::OUTPUTS
            .iter()
            .enumerate()
            .filter(|(_, o)| o.group == def.group && o.unit == def.unit)
            .map(|(k, _)| t.column_scale(k + 1))
            .fold(0.0, f64::max);
        for row in &t.rows {
            let got = rps3_generated::design_outputs(&p, &rps3_model::paper_state(row[0])).unwrap().to_array();
            assert!(rps3_tests::csv::close(def.of(&got), row[c + 1], 1e-9, scale), "t = {}: {} = {} vs {}", row[0], def.name, def.of(&got), row[c + 1]);
        }
    }
}
