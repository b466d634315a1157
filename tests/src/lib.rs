//! Cross-crate tests: golden files, C harness, freshness of generated files
