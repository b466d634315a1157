//! The generated 3-RPS kernels (flat, branch-free Rust) and their safe API
