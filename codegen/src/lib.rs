//! Symbolic generator: expression DAG, exact time derivatives, CSE, Rust and C99 emitters
