// The build scripts that compile the C FMU runtime (fmu/build.rs, fuzz/build.rs,
// tests/build.rs) read its file lists and flags from fmu/src/sources.rs, the one place that
// names them, with this function (`include!`d: build scripts cannot share a crate cheaply).

/// The string literals of `pub const <name>: &[&str] = &[...];` in the text of
/// fmu/src/sources.rs.
fn sources_list(sources_rs: &str, name: &str) -> Vec<String> {
    let head = format!("pub const {name}: &[&str] = &[");
    let start = sources_rs.find(&head).unwrap_or_else(|| panic!("fmu/src/sources.rs: no `{head}`")) + head.len();
    let body = &sources_rs[start..start + sources_rs[start..].find("];").expect("fmu/src/sources.rs: an unterminated list")];
    body.split('"').skip(1).step_by(2).map(str::to_string).collect()
}
