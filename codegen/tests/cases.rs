//! Tests as data: one line per case, `input => expected`, both parsed into one graph; the
//! case passes when they are the same node (hash-consing makes equal expressions one node)
//! and the graph passes the verifier.

use rps3_codegen::parse::parse;
use rps3_codegen::verify::verify_graph;
use rps3_codegen::Graph;

macro_rules! cases {
    ($($input:literal => $expected:literal),* $(,)?) => {
        &[$(($input, $expected)),*]
    };
}

const CASES: &[(&str, &str)] = cases![
    // Simplification while building.
    "x*0" => "0",
    "0*x" => "0",
    "x*1" => "x",
    "x+0" => "x",
    "0+x" => "x",
    "x-0" => "x",
    "0-x" => "-x",
    "-(-x)" => "x",
    "x-x" => "0",
    "x+x" => "2*x",
    "2*3+1" => "7",
    "(2*x)*3" => "6*x",
    "x*(-1)" => "-x",
    "(-x)*(-y)" => "x*y",
    "(-x)*y" => "-(x*y)",
    "x+(-y)" => "x-y",
    "x-(-y)" => "x+y",
    "-(x-y)" => "y-x",
    "(x+y)-x" => "y",
    "x+(y-x)" => "y",
    "x-(x-y)" => "y",
    "(x-y)-x" => "-y",
    "y+x" => "x+y",
    "y*x" => "x*y",
    "x*(1/x)" => "1",
    "1/(1/x)" => "x",
    "x/2" => "0.5*x",
    "sin(-x)" => "-sin(x)",
    "cos(-x)" => "cos(x)",
    "sin(0)" => "0",
    "cos(0)" => "1",
    "sqrt(4)" => "2",
    "x^1" => "x",
    "x^0" => "1",
    "(-x)^2" => "x^2",
    "1/0" => "1/0",
    // Partial derivatives.
    "d/dx x^3" => "3*x^2",
    "d/dx 1/x" => "-((1/x)*(1/x))",
    "d/dx sqrt(x)" => "0.5*(1/sqrt(x))",
    "d/dx sin(x)*cos(x)" => "cos(x)*cos(x)-sin(x)*sin(x)",
    "d/dx y" => "0",
    "d/dx x*y+y" => "y",
    // Total time derivatives along (q, qd, qdd).
    "d/dt sin(beta)" => "cos(beta)*betad",
    "d/dt cos(gamma)" => "-(sin(gamma)*gammad)",
    "d/dt z" => "zd",
    "d/dt betad" => "betadd",
    "d/dt m" => "0",
    "d/dt z*z" => "2*(z*zd)",
    "d/dt m*z" => "m*zd",
    "d/dt sin(beta)*gamma" => "cos(beta)*betad*gamma + sin(beta)*gammad",
    "d/dt (cos(beta)*betad)" => "cos(beta)*betadd - sin(beta)*betad*betad",
    "d/dt d/dt sin(beta)" => "cos(beta)*betadd - sin(beta)*betad*betad",
    "d/dt sqrt(z)" => "0.5*zd*(1/sqrt(z))",
];

fn check(input: &str, expected: &str) -> Result<(), String> {
    let mut g = Graph::new();
    let a = parse(&mut g, input)?;
    let b = parse(&mut g, expected)?;
    verify_graph(&g).map_err(|e| format!("{input}: verifier: {e}"))?;
    if a != b {
        return Err(format!(
            "{input:?} gave {:?}, expected {:?}",
            g.display(a),
            g.display(b)
        ));
    }
    Ok(())
}

#[test]
fn all_cases() {
    let failures: Vec<String> = CASES
        .iter()
        .filter_map(|(i, e)| check(i, e).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

#[test]
fn a_wrong_expectation_fails() {
    assert!(check("d/dt sin(beta)", "cos(beta)*gammad").is_err());
    assert!(check("x*1", "1").is_err());
}

#[test]
fn parse_errors_name_the_position() {
    let mut g = Graph::new();
    let e = parse(&mut g, "sin(x").unwrap_err();
    assert!(e.contains("expected `)`"), "{e}");
    let e = parse(&mut g, "x + * y").unwrap_err();
    assert!(e.contains("at byte 4"), "{e}");
}
