//! `write_fmu`: the archive's contents, and that a failure leaves nothing half written.

use std::io::Read;
use std::path::{Path, PathBuf};

use rps3_fmu::{guid, model_description, write_fmu, FmuKind, Platform};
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
    let fakes = [
        (Platform::Linux64, "fake.so", &b"\x7fELF not really"[..]),
        (Platform::Win64, "fake.dll", b"MZ not really"),
        (Platform::Darwin64, "fake.dylib", b"\xca\xfe\xba\xbe not really"),
    ];
    for (_, name, bytes) in fakes {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let paths: Vec<PathBuf> = fakes.iter().map(|(_, n, _)| dir.join(n)).collect();
    let binaries: Vec<(Platform, &Path)> = fakes.iter().zip(&paths).map(|((p, _, _), f)| (*p, f.as_path())).collect();
    let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    let out = dir.join("RPS3ForwardDynamics.fmu");
    write_fmu(FmuKind::Forward, &binaries, &h2, &out).unwrap();
    let e = entries(&out);
    let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
    let sources: Vec<String> = rps3_fmu::sources::C_FILES
        .iter()
        .chain(rps3_fmu::sources::H_FILES)
        .map(|f| format!("sources/{f}"))
        .collect();
    let mut expected = vec![
        "modelDescription.xml",
        "binaries/linux64/RPS3ForwardDynamics.so",
        "binaries/win64/RPS3ForwardDynamics.dll",
        "binaries/darwin64/RPS3ForwardDynamics.dylib",
        "model.png",
        "documentation/index.html",
        "resources/params.toml",
        "resources/params.txt",
        "resources/model.txt",
    ];
    expected.extend(sources.iter().map(String::as_str));
    assert_eq!(names, expected);
    let entry = |name: &str| &e.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1;
    assert_eq!(
        *entry("modelDescription.xml"),
        model_description(FmuKind::Forward, &h2).into_bytes()
    );
    for (platform, _, bytes) in fakes {
        assert_eq!(entry(&platform.entry("RPS3ForwardDynamics")), bytes);
    }
    // sources/: the files of fmu/c/ and generated/c/ byte for byte.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for f in rps3_fmu::sources::C_FILES.iter().chain(rps3_fmu::sources::H_FILES) {
        let on_disk = [root.join("c").join(f), root.join("../generated/c").join(f)]
            .into_iter()
            .find(|p| p.is_file())
            .unwrap_or_else(|| panic!("{f} is in neither fmu/c/ nor generated/c/"));
        assert_eq!(*entry(&format!("sources/{f}")), std::fs::read(&on_disk).unwrap(), "sources/{f}");
    }
    assert_eq!(*entry("resources/params.txt"), rps3_fmu::params_txt(&h2).into_bytes());
    assert_eq!(*entry("model.png"), rps3_fmu::model_png());
    let g = guid(FmuKind::Forward, &h2);
    assert_eq!(
        String::from_utf8(entry("resources/model.txt").clone()).unwrap(),
        format!("RPS3ForwardDynamics {g}\n")
    );
    let params = Params::parse(
        std::str::from_utf8(entry("resources/params.toml")).unwrap(),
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
    assert_eq!(left, ["RPS3ForwardDynamics.fmu", "fake.dll", "fake.dylib", "fake.so"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_inverse_archive_ships_the_example_motion_file() {
    let dir = scratch("motion");
    let lib = dir.join("fake.so");
    std::fs::write(&lib, b"x").unwrap();
    let out = dir.join("RPS3InverseDynamics.fmu");
    write_fmu(FmuKind::Inverse, &[(Platform::Linux64, &lib)], &Params::paper(), &out).unwrap();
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
        &[(Platform::Linux64, &dir.join("missing.so"))],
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
    let err = write_fmu(FmuKind::Inverse, &[(Platform::Linux64, &lib)], &Params::paper(), &nowhere).unwrap_err();
    assert!(err.to_string().contains("no/such/folder/x.fmu"), "{err}");
    // One platform twice: refused, nothing written.
    let err = write_fmu(FmuKind::Inverse, &[(Platform::Win64, &lib), (Platform::Win64, &lib)], &Params::paper(), &out)
        .unwrap_err();
    assert!(err.to_string().contains("two binaries for win64"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"the previous archive");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// The model description's metadata (issue 15, point 6), read back with a strict XML parser.

/// One element of a parsed XML document (the model description has no text content).
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn all(&self, name: &str) -> impl Iterator<Item = &Element> {
        let name = name.to_string();
        self.children.iter().filter(move |c| c.name == name)
    }

    fn one(&self, name: &str) -> &Element {
        let mut it = self.all(name);
        let first = it.next().unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name));
        assert!(it.next().is_none(), "<{}> has more than one <{name}>", self.name);
        first
    }
}

/// A strict parser for what the model description may contain: a declaration, comments,
/// elements with quoted attributes (the five predefined entities and character references),
/// whitespace between elements. Anything else, mismatched tags and duplicate attributes
/// panic with the position.
fn parse_xml(text: &str) -> Element {
    fn unescape(s: &str, at: usize) -> String {
        let mut out = String::new();
        let mut rest = s;
        while let Some(i) = rest.find('&') {
            out.push_str(&rest[..i]);
            let end = rest[i..].find(';').unwrap_or_else(|| panic!("{at}: unterminated entity"));
            let ent = &rest[i + 1..i + end];
            out.push(match ent {
                "amp" => '&',
                "lt" => '<',
                "gt" => '>',
                "quot" => '"',
                "apos" => '\'',
                _ if ent.starts_with("#x") => char::from_u32(u32::from_str_radix(&ent[2..], 16).unwrap()).unwrap(),
                _ if ent.starts_with('#') => char::from_u32(ent[1..].parse().unwrap()).unwrap(),
                _ => panic!("{at}: unknown entity &{ent};"),
            });
            rest = &rest[i + end + 1..];
        }
        out + rest
    }
    let name_end = |s: &str| s.find(|c: char| !(c.is_ascii_alphanumeric() || "_:.-".contains(c))).unwrap_or(s.len());
    let b = text;
    let mut i = 0;
    if b.starts_with("<?xml") {
        i = b.find("?>").expect("declaration") + 2;
    }
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    while i < b.len() {
        let rest = &b[i..];
        if rest.starts_with("<!--") {
            let end = rest.find("-->").unwrap_or_else(|| panic!("{i}: unterminated comment"));
            assert!(!rest[4..end].contains("--"), "{i}: -- inside a comment");
            i += end + 3;
        } else if let Some(r) = rest.strip_prefix("</") {
            let n = name_end(r);
            assert_eq!(&r[n..n + 1], ">", "{i}: end tag");
            let done = stack.pop().unwrap_or_else(|| panic!("{i}: </{}> without a start tag", &r[..n]));
            assert_eq!(done.name, r[..n], "{i}: mismatched end tag");
            match stack.last_mut() {
                Some(parent) => parent.children.push(done),
                None => {
                    assert!(root.is_none(), "{i}: a second root element");
                    root = Some(done);
                }
            }
            i += 2 + n + 1;
        } else if let Some(r) = rest.strip_prefix('<') {
            assert!(root.is_none(), "{i}: an element after the root");
            let n = name_end(r);
            assert!(n > 0, "{i}: element name");
            let mut e = Element { name: r[..n].to_string(), attrs: Vec::new(), children: Vec::new() };
            let mut j = i + 1 + n;
            let empty = loop {
                let t = b[j..].trim_start();
                j = b.len() - t.len();
                if t.starts_with("/>") {
                    j += 2;
                    break true;
                }
                if t.starts_with('>') {
                    j += 1;
                    break false;
                }
                assert!(b[j - 1..j].chars().all(char::is_whitespace), "{j}: attributes need white space between them");
                let k = name_end(t);
                assert!(k > 0 && t[k..].starts_with("=\""), "{j}: attribute in <{}>", e.name);
                let key = t[..k].to_string();
                let v = &t[k + 2..];
                let close = v.find('"').unwrap_or_else(|| panic!("{j}: unterminated value"));
                assert!(!v[..close].contains('<'), "{j}: '<' in an attribute value");
                assert!(e.attr(&key).is_none(), "{j}: duplicate attribute {key} in <{}>", e.name);
                e.attrs.push((key, unescape(&v[..close], j)));
                j += k + 2 + close + 1;
            };
            i = j;
            if empty {
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            } else {
                stack.push(e);
            }
        } else {
            let n = rest.find('<').unwrap_or(rest.len());
            assert!(rest[..n].trim().is_empty(), "{i}: text content {:?}", &rest[..n.min(40)]);
            i += n;
        }
    }
    assert!(stack.is_empty(), "unclosed <{}>", stack.last().unwrap().name);
    root.expect("a root element")
}

/// The robots the metadata is checked on: the paper's, h2 (params/h2.toml), and the paper
/// robot with a `[hydraulics]` table (every type and bound the inverse FMU can have).
fn robots() -> Vec<(&'static str, Params)> {
    let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    let mut f = Params::paper().into_inner();
    f.hydraulics = Some(rps3_model::Hydraulics {
        bore_diameter: 0.1,
        rod_diameter: 0.05,
        return_pressure: 2e5,
        supply_pressure: Some(2.1e7),
    });
    vec![("paper", Params::paper()), ("h2", h2), ("hydraulic", Params::new(f).unwrap())]
}

/// A number of the model description (xs:double, infinities `INF`, `-INF`).
fn xs_double(s: &str) -> f64 {
    match s {
        "INF" => f64::INFINITY,
        "-INF" => f64::NEG_INFINITY,
        _ => s.parse().unwrap_or_else(|e| panic!("{s:?}: {e}")),
    }
}

fn descriptions() -> Vec<(String, FmuKind, Params, Element)> {
    let mut out = Vec::new();
    for (robot, p) in robots() {
        for kind in FmuKind::ALL {
            let xml = parse_xml(&model_description(kind, &p));
            out.push((format!("{robot} {kind:?}"), kind, p.clone(), xml));
        }
    }
    out
}

#[test]
fn every_real_variable_has_a_declared_type_of_its_unit_and_every_type_is_used() {
    for (what, kind, p, md) in descriptions() {
        let units: Vec<(&str, Vec<(&str, f64)>)> = md
            .one("UnitDefinitions")
            .all("Unit")
            .map(|u| {
                let display = u.all("DisplayUnit").map(|d| (d.attr("name").unwrap(), xs_double(d.attr("factor").unwrap_or("1")))).collect();
                (u.attr("name").unwrap(), display)
            })
            .collect();
        let types: Vec<&Element> = md.one("TypeDefinitions").all("SimpleType").collect();
        let variables: Vec<&Element> = md.one("ModelVariables").all("ScalarVariable").collect();
        let table = rps3_fmu::variables::table(kind, &p);
        assert_eq!(variables.len(), table.len(), "{what}");
        let mut used = std::collections::BTreeSet::new();
        let mut vrs = std::collections::BTreeSet::new();
        for (sv, v) in variables.iter().zip(&table) {
            let name = sv.attr("name").unwrap();
            assert_eq!(name, v.name, "{what}");
            assert_eq!(sv.attr("valueReference"), Some(v.vr.to_string().as_str()), "{what} {name}");
            assert!(vrs.insert(v.vr), "{what}: value reference {} twice", v.vr);
            assert_eq!(sv.children.len(), 1, "{what} {name}");
            let el = &sv.children[0];
            let Some(declared) = el.attr("declaredType") else {
                assert_eq!(el.name, "String", "{what}: {name} ({}) has no declaredType", el.name);
                continue;
            };
            used.insert(declared);
            let ty = types.iter().find(|t| t.attr("name") == Some(declared)).unwrap_or_else(|| panic!("{what}: {name}: type {declared} is not defined"));
            assert_eq!(ty.children.len(), 1);
            let def = &ty.children[0];
            assert_eq!(def.name, el.name, "{what}: {name} is {} of a {} type", el.name, def.name);
            assert!(types.iter().all(|t| t.attr("name") != Some(name)), "{what}: a type named like the variable {name}");
            if el.name != "Real" {
                continue;
            }
            let unit = el.attr("unit").unwrap_or_else(|| panic!("{what}: {name} has no unit"));
            assert_eq!(def.attr("unit"), Some(unit), "{what}: {name}: the unit of {declared}");
            assert_eq!(Some(unit), v.unit, "{what} {name}");
            assert!(def.attr("quantity").is_some_and(|q| !q.is_empty()), "{what}: {declared} has no quantity");
            let (_, display) = units.iter().find(|(u, _)| *u == unit).unwrap_or_else(|| panic!("{what}: unit {unit} is not defined"));
            for d in [def.attr("displayUnit"), el.attr("displayUnit")].into_iter().flatten() {
                let factor = display.iter().find(|(n, _)| *n == d).unwrap_or_else(|| panic!("{what}: display unit {d} of {unit} is not defined")).1;
                assert!(factor.is_finite() && factor > 0.0, "{what}: {d}");
            }
            if let Some(n) = def.attr("nominal") {
                assert!(xs_double(n) > 0.0, "{what}: nominal of {declared}");
            }
        }
        for t in &types {
            let n = t.attr("name").unwrap();
            assert!(used.contains(n), "{what}: type {n} is defined but not used");
        }
        // The types and display units an engineer expects.
        let display_of = |ty: &str| {
            let t = types.iter().find(|t| t.attr("name") == Some(ty)).unwrap_or_else(|| panic!("{what}: no type {ty}"));
            (t.children[0].attr("quantity").unwrap().to_string(), t.children[0].attr("displayUnit").map(str::to_string))
        };
        for (ty, quantity, display) in [("Angle", "Angle", Some("deg")), ("Force", "Force", Some("kN")), ("Length", "Length", Some("mm")), ("Mass", "Mass", None), ("MomentOfInertia", "MomentOfInertia", None)] {
            assert_eq!(display_of(ty), (quantity.to_string(), display.map(str::to_string)), "{what} {ty}");
        }
        let deg = units.iter().find(|(u, _)| *u == "rad").unwrap().1.iter().find(|(n, _)| *n == "deg").unwrap().1;
        assert!((deg * std::f64::consts::PI - 180.0).abs() < 1e-12, "{what}: deg = {deg} rad");
        if what.starts_with("hydraulic Inverse") {
            assert_eq!(display_of("Pressure"), ("Pressure".into(), Some("bar".into())));
            assert_eq!(display_of("VolumeFlowRate").1.as_deref(), Some("l/min"));
            assert_eq!(display_of("Power").1.as_deref(), Some("kW"));
            let bar = units.iter().find(|(u, _)| *u == "Pa").unwrap().1[0];
            assert_eq!(bar.0, "bar");
            assert!((bar.1 * 1e5 - 1.0).abs() < 1e-15);
        }
    }
}

#[test]
fn min_start_and_max_are_in_order_and_only_the_validated_bounds_are_stated() {
    for (what, _, _, md) in descriptions() {
        let types: Vec<&Element> = md.one("TypeDefinitions").all("SimpleType").collect();
        let mut bounded = Vec::new();
        for sv in md.one("ModelVariables").all("ScalarVariable") {
            let name = sv.attr("name").unwrap();
            let el = &sv.children[0];
            let ty = el.attr("declaredType").and_then(|d| types.iter().find(|t| t.attr("name") == Some(d))).map(|t| &t.children[0]);
            let bound = |k: &str| el.attr(k).or_else(|| ty.and_then(|t| t.attr(k))).map(xs_double);
            let (min, max) = (bound("min"), bound("max"));
            if let (Some(lo), Some(hi)) = (min, max) {
                assert!(lo <= hi, "{what}: {name}: min {lo} > max {hi}");
            }
            if let Some(start) = el.attr("start").filter(|_| el.name == "Real") {
                let s = xs_double(start);
                assert!(min.is_none_or(|m| m <= s), "{what}: {name} = {s} below min {min:?}");
                assert!(max.is_none_or(|m| s <= m), "{what}: {name} = {s} above max {max:?}");
            }
            if min.is_some() || max.is_some() {
                bounded.push((name.to_string(), min, max));
            }
        }
        let find = |n: &str| bounded.iter().find(|(b, _, _)| b == n).map(|(_, lo, hi)| (*lo, *hi));
        let zero = Some((Some(0.0), None));
        for n in ["platform.mass", "cylinder.mass", "piston.mass", "piston.com_from_tip", "cylinder.inertia_axial", "platform.inertia[2,2]", "limits.leg_length[1]"] {
            assert_eq!(find(n), zero, "{what}: {n}");
        }
        assert_eq!(find("limits.det_ja_ratio"), Some((Some(0.0), Some(1.0))), "{what}");
        // Validation bounds none of these (any sign, a product of inertia, unbounded limits).
        for n in ["gravity[3]", "leg[1].base[1]", "platform.inertia[2,3]", "limits.z[1]", "limits.home[1]", "F_ext_z"] {
            assert_eq!(find(n), None, "{what}: {n} has bounds");
        }
        if what.contains("Forward") {
            assert_eq!(find("integrator_step"), zero, "{what}");
            assert_eq!(find("z_start"), None, "{what}");
        }
        if what.starts_with("hydraulic Inverse") {
            for n in ["hydraulics.bore_diameter", "hydraulics.rod_diameter", "hydraulics.return_pressure", "hydraulics.supply_pressure"] {
                assert_eq!(find(n), zero, "{what}: {n}");
            }
            assert_eq!(find("side2"), Some((Some(-1.0), Some(1.0))), "{what}");
        }
    }
}

#[test]
fn trajectory_is_an_enumeration_read_and_set_as_an_integer() {
    for (what, kind, p, md) in descriptions() {
        let types: Vec<&Element> = md.one("TypeDefinitions").all("SimpleType").collect();
        let enums: Vec<&&Element> = types.iter().filter(|t| t.children[0].name == "Enumeration").collect();
        let sv = md.one("ModelVariables").all("ScalarVariable").find(|s| s.attr("name") == Some("trajectory"));
        if kind == FmuKind::Forward {
            assert!(sv.is_none() && enums.is_empty(), "{what}");
            continue;
        }
        let sv = sv.unwrap();
        assert_eq!((sv.attr("causality"), sv.attr("variability"), sv.attr("initial")), (Some("parameter"), Some("fixed"), Some("exact")));
        let el = &sv.children[0];
        assert_eq!(el.name, "Enumeration", "{what}");
        assert_eq!(el.attr("start"), Some("1"), "{what}: builtin by default");
        assert_eq!(enums.len(), 1, "{what}");
        assert_eq!(el.attr("declaredType"), enums[0].attr("name"));
        let items: Vec<(&str, &str)> = enums[0].children[0].all("Item").map(|i| (i.attr("name").unwrap(), i.attr("value").unwrap())).collect();
        assert_eq!(items, [("inputs", "0"), ("builtin", "1")], "{what}");
        assert!(enums[0].children[0].all("Item").all(|i| i.attr("description").is_some_and(|d| !d.is_empty())));
        // The runtime keeps the FMI 2.0 rule for enumerations: fmi2SetInteger/fmi2GetInteger.
        let t = rps3_fmu::variables::table(kind, &p);
        let v = t.iter().find(|v| v.name == "trajectory").unwrap();
        assert_eq!((v.var_type, v.start), (rps3_fmu::variables::VarType::Integer, Some(1.0)));
    }
}

/// xs:dateTime: `YYYY-MM-DDThh:mm:ss`, optional fraction, optional `Z` or `+hh:mm`.
fn is_xs_date_time(s: &str) -> bool {
    let digits = |r: std::ops::Range<usize>| s.get(r.clone()).is_some_and(|d| d.len() == r.len() && d.bytes().all(|c| c.is_ascii_digit()));
    let num = |r: std::ops::Range<usize>| s[r].parse::<u32>().unwrap();
    if s.len() < 19 || !(digits(0..4) && digits(5..7) && digits(8..10) && digits(11..13) && digits(14..16) && digits(17..19)) {
        return false;
    }
    if (&s[4..5], &s[7..8], &s[10..11], &s[13..14], &s[16..17]) != ("-", "-", "T", ":", ":") {
        return false;
    }
    let ok = (1..=12).contains(&num(5..7)) && (1..=31).contains(&num(8..10)) && num(11..13) < 24 && num(14..16) < 60 && num(17..19) < 60;
    let mut rest = &s[19..];
    if let Some(f) = rest.strip_prefix('.') {
        let n = f.find(|c: char| !c.is_ascii_digit()).unwrap_or(f.len());
        if n == 0 {
            return false;
        }
        rest = &f[n..];
    }
    let zone = rest.is_empty()
        || rest == "Z"
        || (rest.len() == 6 && (rest.starts_with('+') || rest.starts_with('-')) && &rest[3..4] == ":" && rest[1..3].parse::<u32>().is_ok_and(|h| h <= 14) && rest[4..6].parse::<u32>().is_ok_and(|m| m < 60));
    ok && zone
}

#[test]
fn the_header_names_date_author_copyright_license_and_version() {
    assert!(is_xs_date_time("2026-12-13T03:55:26Z") && is_xs_date_time("2002-05-30T09:00:00") && is_xs_date_time("2002-05-30T09:00:00.5+02:00"));
    for bad in ["2026-12-13", "2026-13-13T03:55:26Z", "2026-12-13 03:55:26Z", "2026-12-13T03:55:26UTC", "26-12-13T03:55:26Z", "2026-12-13T24:00:00Z"] {
        assert!(!is_xs_date_time(bad), "{bad}");
    }
    // The workspace's license, read from its Cargo.toml.
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml")).unwrap();
    let license = manifest
        .lines()
        .find_map(|l| l.strip_prefix("license = \""))
        .and_then(|l| l.strip_suffix('"'))
        .expect("the workspace license");
    for (what, _, _, md) in descriptions() {
        let date = md.attr("generationDateAndTime").unwrap_or_else(|| panic!("{what}: no generationDateAndTime"));
        assert!(is_xs_date_time(date), "{what}: {date:?} is not an xs:dateTime");
        assert_eq!(md.attr("license"), Some(license), "{what}");
        assert_eq!(md.attr("version"), Some(env!("CARGO_PKG_VERSION")), "{what}");
        assert!(md.attr("author").is_some_and(|a| !a.is_empty()), "{what}");
        let copyright = md.attr("copyright").unwrap();
        assert!(copyright.contains(&date[..4]) && copyright.contains(md.attr("author").unwrap()), "{what}: {copyright}");
        assert!(md.attr("generationTool").unwrap().starts_with("rpsgen "), "{what}");
        // The GUID is the one the shared library recomputes from the model and parameters.
        assert!(md.attr("guid").is_some_and(|g| g.len() == 38), "{what}");
    }
    // Reproducible: the same model, the same description (no clock in it).
    let p = Params::paper();
    assert_eq!(model_description(FmuKind::Inverse, &p), model_description(FmuKind::Inverse, &p));
}

#[test]
fn both_interfaces_list_the_shipped_c_sources() {
    for (what, _, _, md) in descriptions() {
        for interface in ["CoSimulation", "ModelExchange"] {
            let files: Vec<&str> = md.one(interface).one("SourceFiles").all("File").map(|f| f.attr("name").unwrap()).collect();
            assert_eq!(files, rps3_fmu::sources::C_FILES, "{what} {interface}");
        }
    }
}
