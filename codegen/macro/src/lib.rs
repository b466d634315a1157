//! Proc-macro front of rps3-codegen: expands the symbolic model into flat Rust kernels
