//! Reference solver: the 3-RPS inverse and forward dynamics of MODEL.md, numerically with nalgebra
