//! Symbolic generator: expression DAG, exact time derivatives, CSE, Rust and C99 emitters.
//!
//! Pipeline: [`model`] builds MODEL.md on a hash-consed [`dag::Graph`] (CSE by
//! construction, simplification while building), [`diff`] takes exact derivatives on the
//! graph, [`kernel`] removes dead nodes, counts operations and schedules statements,
//! [`verify`] checks the invariants, and [`emit`] prints C99 or Rust through one
//! `fmt::Write` sink. Only [`write`](mod@write) touches the file system.

pub mod dag;
pub mod diff;
pub mod emit;
pub mod hoist;
pub mod kernel;
pub mod matrix;
pub mod model;
pub mod parse;
pub mod schedule;
pub mod verify;
pub mod write;

pub use dag::{Graph, Node, NodeId, SymId};
pub use kernel::{Kernel, OpCounts};
