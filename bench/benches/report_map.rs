//! The design report's workspace map: a 200 x 200 (beta, gamma) grid at the paper robot's
//! home height through the batch API (target: under one second).
//!
//!     cargo bench -p rps3-bench --bench report_map

use criterion::{criterion_group, criterion_main, Criterion};
use rps3_model::Params;

fn map(c: &mut Criterion) {
    let p = Params::paper();
    let mut g = c.benchmark_group("report");
    g.sample_size(20);
    g.bench_function("workspace_map_200x200", |b| {
        b.iter(|| rpsgen::report::workspace_map(&p, 0.516, [-0.2, 0.2], [-0.2, 0.2], 200))
    });
    g.finish();
}

criterion_group!(benches, map);
criterion_main!(benches);
