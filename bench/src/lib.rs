//! Criterion benchmarks of every engine
