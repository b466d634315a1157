//! `write_fmu`: the archive's contents, and that a failure leaves nothing half written.

use std::io::Read;
use std::path::PathBuf;

use rps3_fmu::{guid, model_description, write_fmu, FmuKind};
use rps3_model::Params;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rps3-fmu-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(path: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().to_string(), bytes)
        })
        .collect()
}

#[test]
fn the_archive_holds_description_binary_documentation_and_resources() {
    let dir = scratch("layout");
    let lib = dir.join("fake.so");
    std::fs::write(&lib, b"\x7fELF not really").unwrap();
    let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    let out = dir.join("RPS3ForwardDynamics.fmu");
    write_fmu(FmuKind::Forward, &lib, &h2, &out).unwrap();
    let e = entries(&out);
    let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/linux64/RPS3ForwardDynamics.so",
            "documentation/index.html",
            "resources/params.toml",
            "resources/model.txt"
        ]
    );
    assert_eq!(
        e[0].1,
        model_description(FmuKind::Forward, &h2).into_bytes()
    );
    assert_eq!(e[1].1, b"\x7fELF not really");
    let g = guid(FmuKind::Forward, &h2);
    assert_eq!(
        String::from_utf8(e[4].1.clone()).unwrap(),
        format!("RPS3ForwardDynamics {g}\n")
    );
    let params = Params::parse(
        std::str::from_utf8(&e[3].1).unwrap(),
        rps3_model::Format::Toml,
        "resources",
    )
    .unwrap();
    assert_eq!(
        params.to_array().map(f64::to_bits),
        h2.to_array().map(f64::to_bits)
    );
    // Only the archive is left in the folder: no temporary file.
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|d| d.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["RPS3ForwardDynamics.fmu", "fake.so"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_inverse_archive_ships_the_example_motion_file() {
    let dir = scratch("motion");
    let lib = dir.join("fake.so");
    std::fs::write(&lib, b"x").unwrap();
    let out = dir.join("RPS3InverseDynamics.fmu");
    write_fmu(FmuKind::Inverse, &lib, &Params::paper(), &out).unwrap();
    let e = entries(&out);
    let (name, text) = rps3_fmu::EXAMPLE_MOTION;
    let found = e.iter().find(|(n, _)| *n == format!("resources/{name}")).expect("resources/lift.toml");
    assert_eq!(found.1, text.as_bytes());
    // A valid motion inside the paper robot's workspace.
    let m = rps3_model::motion::Motion::parse(text, name).unwrap();
    let p = Params::paper();
    for (_, q) in &m.waypoints {
        let k = rps3_model::home_pose(&p.to_array(), q);
        p.workspace().check(q, &k.leg_len, k.det_ja).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_write_keeps_the_old_archive_and_leaves_no_temporary_file() {
    let dir = scratch("atomic");
    let out = dir.join("RPS3InverseDynamics.fmu");
    std::fs::write(&out, b"the previous archive").unwrap();
    let err = write_fmu(
        FmuKind::Inverse,
        &dir.join("missing.so"),
        &Params::paper(),
        &out,
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("missing.so: cannot read the shared library"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"the previous archive");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 1);
    // A folder that does not exist: an error naming the archive.
    let lib = dir.join("lib.so");
    std::fs::write(&lib, b"x").unwrap();
    let nowhere = dir.join("no/such/folder/x.fmu");
    let err = write_fmu(FmuKind::Inverse, &lib, &Params::paper(), &nowhere).unwrap_err();
    assert!(err.to_string().contains("no/such/folder/x.fmu"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
