//! Arbitrary inputs through the C entry points: whatever the bits of the parameters and the
//! state, a call returns a documented status, never the internal-error code (a caught
//! panic), and a success never carries a non-finite number.

use rps3::*;

struct Bits(u64);

impl Bits {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// A value from a mix of regimes: any bit pattern (NaN payloads, subnormals, huge), a
    /// special value, a small perturbation of `near`, or a plain number.
    fn value(&mut self, near: f64) -> f64 {
        let r = self.next();
        let unit = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        match r % 8 {
            0 => f64::from_bits(self.next()),
            1 => [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                f64::MAX,
                f64::MIN_POSITIVE,
            ][(r >> 8) as usize % 7],
            2 | 3 => (unit - 0.5) * 10f64.powi((r >> 8) as i32 % 12 - 4),
            _ => near * (1.0 + (unit - 0.5) * 1e-3 * ((r >> 8) % 4) as f64),
        }
    }
}

const DOCUMENTED: [i32; 11] = [
    RPS3_OK,
    RPS3_ERR_NULL_POINTER,
    RPS3_ERR_NON_FINITE_INPUT,
    RPS3_ERR_SINGULAR_POSE,
    RPS3_ERR_INVALID_PARAMS,
    RPS3_ERR_IO,
    RPS3_ERR_INTERNAL,
    RPS3_ERR_LEG_LENGTH,
    RPS3_ERR_SINGULAR_MASS,
    RPS3_ERR_NON_FINITE_OUTPUT,
    RPS3_ERR_BAD_ARGUMENT,
];

#[test]
// `u64::is_multiple_of` needs Rust 1.87; the workspace's rust-version is 1.80.
#[allow(clippy::manual_is_multiple_of)]
fn arbitrary_inputs_give_documented_statuses_and_finite_results() {
    let mut paper = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut paper) }, RPS3_OK);
    let paper_flat = paper.to_array();
    let nominal = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut bits = Bits(0x0DDB_A11C_AFE5_EED5);
    let mut seen = std::collections::BTreeMap::new();
    for k in 0..20_000 {
        // Mostly the paper robot, sometimes with a few fields replaced.
        let mut flat = paper_flat;
        if k % 4 == 0 {
            for _ in 0..1 + bits.next() % 3 {
                let i = (bits.next() % flat.len() as u64) as usize;
                flat[i] = bits.value(flat[i]);
            }
        }
        let p = rps3_params::from_array(&flat);
        let s: Vec<f64> = nominal
            .iter()
            .map(|&v| {
                if bits.next() % 3 == 0 {
                    bits.value(v)
                } else {
                    v + 0.01 * (bits.next() % 7) as f64
                }
            })
            .collect();
        let (mut out, mut qdd) = (rps3_output::default(), [0.0; 3]);
        let force = [bits.value(8600.0), bits.value(4700.0), bits.value(4700.0)];
        let inv = unsafe {
            rps3_inverse_dynamics_full(&p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), &mut out)
        };
        let fwd = unsafe {
            rps3_forward_dynamics(
                &p,
                s.as_ptr(),
                s[3..].as_ptr(),
                force.as_ptr(),
                qdd.as_mut_ptr(),
            )
        };
        for status in [inv, fwd] {
            assert!(
                DOCUMENTED.contains(&status) && status != RPS3_ERR_INTERNAL,
                "status {status} for {flat:?} {s:?}"
            );
        }
        if inv == RPS3_OK {
            let o = [
                out.force,
                out.leg_len,
                out.leg_rate,
                out.leg_acc,
                [out.x, out.y, out.xd],
                [out.yd, out.det_ja, 0.0],
            ];
            assert!(
                o.iter().flatten().all(|v| v.is_finite()),
                "non-finite output {out:?} for {s:?}"
            );
        }
        if fwd == RPS3_OK {
            assert!(qdd.iter().all(|v| v.is_finite()), "non-finite qdd {qdd:?}");
        }
        *seen.entry(inv).or_insert(0) += 1;
        *seen.entry(fwd).or_insert(0) += 1;
    }
    // The generator reaches the interesting statuses.
    for status in [
        RPS3_OK,
        RPS3_ERR_NON_FINITE_INPUT,
        RPS3_ERR_INVALID_PARAMS,
        RPS3_ERR_NON_FINITE_OUTPUT,
    ] {
        assert!(
            seen.get(&status).copied().unwrap_or(0) > 20,
            "status {status} reached rarely: {seen:?}"
        );
    }
    println!("statuses: {seen:?}");
}
