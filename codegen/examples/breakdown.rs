use rps3_codegen::kernel::{Kernel, Output};
use rps3_codegen::model::*;
use rps3_codegen::Graph;
fn main() {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let c = build_chain(&mut g, &ps, &st);
    let sets: Vec<(&str, Vec<_>)> = vec![
        ("leg_len", c.leg_len.to_vec()),
        ("leg_rate", c.leg_rate.to_vec()),
        ("leg_acc", c.leg_acc.to_vec()),
        ("det_ja", vec![c.det_ja]),
        ("xy xd yd", vec![c.x, c.y, c.xd, c.yd]),
        ("kin all", [c.leg_len.to_vec(), c.leg_rate.to_vec(), c.leg_acc.to_vec(), vec![c.det_ja, c.x, c.y, c.xd, c.yd]].concat()),
        ("force", c.force.to_vec()),
    ];
    for (n, v) in sets {
        let k = Kernel { name: n.into(), doc: String::new(), graph: g.clone(), inputs: vec![], outputs: vec![Output { name: "o".into(), labels: vec![], nodes: v }] };
        println!("{n:10} {}", k.op_counts());
    }
}
