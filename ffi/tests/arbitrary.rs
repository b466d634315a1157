//! Arbitrary inputs through the C entry points: whatever the bits of the parameters, their
//! limits and the state, a call returns a documented status, never the internal-error code
//! (a caught panic); a success never carries a non-finite number nor a state outside the
//! workspace limits (MODEL.md section 14); the explain functions return the same status,
//! with a message that says why. The joint reactions share the inverse dynamics' verdict;
//! the hydraulic quantities of arbitrary cylinder sizes refuse exactly what
//! rps3_hydraulics_validate refuses.

use std::ffi::{c_char, CStr};

use rps3::*;
use rps3_model::{Workspace, N_LIMITS, N_PARAMS};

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

const DOCUMENTED: [i32; 13] = [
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
    RPS3_ERR_WORKSPACE,
    RPS3_ERR_NO_HYDRAULICS,
];

/// The message an explain function wrote into `buf`.
fn text(buf: &[c_char]) -> String {
    let bytes: Vec<u8> = buf.iter().map(|&c| c as u8).collect();
    CStr::from_bytes_until_nul(&bytes)
        .expect("NUL-terminated")
        .to_str()
        .expect("UTF-8")
        .to_string()
}

#[test]
#[allow(clippy::manual_is_multiple_of)]
fn arbitrary_inputs_give_documented_statuses_and_finite_results() {
    let mut paper = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut paper) }, RPS3_OK);
    let mut all = [0.0; N_PARAMS + N_LIMITS];
    all[..N_PARAMS].copy_from_slice(&paper.to_array());
    all[N_PARAMS..].copy_from_slice(&paper.limits_array());
    let nominal = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut bits = Bits(0x0DDB_A11C_AFE5_EED5);
    let mut seen = std::collections::BTreeMap::new();
    let mut workspace_keys = std::collections::BTreeMap::new();
    let mut seen_validation = std::collections::BTreeMap::new();
    let mut seen_hydraulics = std::collections::BTreeMap::new();
    for k in 0..20_000 {
        // Mostly the paper robot, sometimes with a few fields (parameters or limits) replaced.
        let mut v = all;
        if k % 4 == 0 {
            for _ in 0..1 + bits.next() % 3 {
                // Every other edit is of a limit, so that the 12 limits are reached as often
                // as the 45 parameters.
                let i = if bits.next() % 2 == 0 {
                    N_PARAMS + (bits.next() % N_LIMITS as u64) as usize
                } else {
                    (bits.next() % N_PARAMS as u64) as usize
                };
                v[i] = bits.value(v[i]);
            }
        }
        let flat: [f64; N_PARAMS] = v[..N_PARAMS].try_into().unwrap();
        let lim: [f64; N_LIMITS] = v[N_PARAMS..].try_into().unwrap();
        let p = rps3_params::from_arrays(&flat, &lim);
        let mut s: Vec<f64> = nominal
            .iter()
            .map(|&v| {
                if bits.next() % 3 == 0 {
                    bits.value(v)
                } else {
                    v + 0.01 * (bits.next() % 7) as f64
                }
            })
            .collect();
        if k % 5 == 1 {
            // Down through the singular pose (z = 0.0615 m) to below z = 0.
            s[0] = 0.7 - 0.8 * (bits.next() % 1000) as f64 / 1000.0;
        }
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
                "status {status} for {flat:?} {lim:?} {s:?}"
            );
        }
        // Validation: exactly the full rules of rps3_model, on the parameters and the limits;
        // a set it accepts is never refused by the evaluation functions' cheap check.
        let validated = unsafe { rps3_params_validate(&p, std::ptr::null_mut(), 0) };
        let valid = rps3_model::Params::from_arrays(&flat, &lim).is_ok();
        assert_eq!(
            validated == RPS3_OK,
            valid,
            "rps3_params_validate {validated} for {lim:?}"
        );
        assert!(validated == RPS3_OK || validated == RPS3_ERR_INVALID_PARAMS);
        if valid {
            assert_ne!(
                inv, RPS3_ERR_INVALID_PARAMS,
                "refused a valid set: {flat:?} {lim:?}"
            );
            assert_ne!(
                fwd, RPS3_ERR_INVALID_PARAMS,
                "refused a valid set: {flat:?} {lim:?}"
            );
        }
        *seen_validation.entry(valid).or_insert(0) += 1;
        // The explain functions: the same status, "" on success, else a message; for the
        // workspace, one that names a limit's key.
        let mut buf = [0x55 as c_char; 512];
        let inv_explained = unsafe {
            rps3_inverse_dynamics_explain(
                &p,
                s.as_ptr(),
                s[3..].as_ptr(),
                s[6..].as_ptr(),
                buf.as_mut_ptr(),
                buf.len(),
            )
        };
        let inv_msg = text(&buf);
        let fwd_explained = unsafe {
            rps3_forward_dynamics_explain(
                &p,
                s.as_ptr(),
                s[3..].as_ptr(),
                force.as_ptr(),
                buf.as_mut_ptr(),
                buf.len(),
            )
        };
        let fwd_msg = text(&buf);
        for (status, explained, msg) in [
            (inv, inv_explained, &inv_msg),
            (fwd, fwd_explained, &fwd_msg),
        ] {
            assert_eq!(
                status, explained,
                "explained status ({msg:?}) for {lim:?} {s:?}"
            );
            assert_eq!(
                status == RPS3_OK,
                msg.is_empty(),
                "status {status}, message {msg:?}"
            );
            if status == RPS3_ERR_WORKSPACE {
                let key = [
                    "limits.leg_length",
                    "limits.z",
                    "limits.beta",
                    "limits.gamma",
                    "limits.det_ja_ratio",
                ]
                .into_iter()
                .find(|key| msg.contains(&format!(" {key} ")))
                .unwrap_or_else(|| panic!("workspace message names no limit: {msg:?}"));
                *workspace_keys.entry(key).or_insert(0) += 1;
            }
        }
        if inv == RPS3_OK {
            // The accepted state lies inside the limits of the struct.
            let ws = Workspace::from_flat(&flat, &lim);
            let q = [s[0], s[1], s[2]];
            assert!(
                ws.check(&q, &out.leg_len, out.det_ja).is_ok(),
                "accepted a state outside the workspace: {out:?} for {lim:?} {s:?}"
            );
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
            // Forward dynamics accepts the pose only inside the workspace: the inverse
            // dynamics at the same pose (whatever qdd) is not refused for the workspace.
            assert_ne!(
                inv, RPS3_ERR_WORKSPACE,
                "forward accepted a pose that inverse refuses: {lim:?} {s:?}"
            );
        }
        // The joint reactions: the verdict of the inverse dynamics (or a non-finite
        // reaction), finite numbers on success.
        let mut r = rps3_reactions::default();
        let reactions = unsafe {
            rps3_joint_reactions(&p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), &mut r)
        };
        assert!(
            reactions == inv || (inv == RPS3_OK && reactions == RPS3_ERR_NON_FINITE_OUTPUT),
            "reactions {reactions}, inverse {inv} for {lim:?} {s:?}"
        );
        if reactions == RPS3_OK {
            assert!(r.to_array().iter().all(|v| v.is_finite()), "{r:?}");
        }
        // The hydraulic quantities of arbitrary sizes and of the forces and rates: a
        // documented status, the verdict of rps3_hydraulics_validate on the sizes, and
        // finite results (margins: unless there is no supply pressure).
        let h = rps3_hydraulics {
            bore_diameter: bits.value(0.1),
            rod_diameter: bits.value(0.056),
            return_pressure: bits.value(3e5),
            supply_pressure: bits.value(2.1e7),
        };
        let mut ho = rps3_hydraulic_output::default();
        let hq = unsafe {
            rps3_hydraulic_quantities(&h, out.force.as_ptr(), out.leg_rate.as_ptr(), &mut ho)
        };
        assert!(DOCUMENTED.contains(&hq) && hq != RPS3_ERR_INTERNAL, "{hq}");
        let h_valid = unsafe { rps3_hydraulics_validate(&h, std::ptr::null_mut(), 0) };
        assert_eq!(hq == RPS3_ERR_INVALID_PARAMS, h_valid != RPS3_OK, "{h:?}");
        if hq == RPS3_OK {
            let defined = [ho.pressure, ho.side, ho.flow, ho.power];
            assert!(defined.iter().flatten().all(|v| v.is_finite()), "{ho:?}");
            assert_eq!(
                ho.margin.iter().all(|v| v.is_finite()),
                !h.supply_pressure.is_nan(),
                "{ho:?}"
            );
        }
        *seen.entry(reactions).or_insert(0) += 1;
        *seen_hydraulics.entry(hq).or_insert(0) += 1;
        *seen.entry(inv).or_insert(0) += 1;
        *seen.entry(fwd).or_insert(0) += 1;
    }
    // The generator reaches the interesting statuses.
    for status in [
        RPS3_OK,
        RPS3_ERR_NON_FINITE_INPUT,
        RPS3_ERR_INVALID_PARAMS,
        RPS3_ERR_NON_FINITE_OUTPUT,
        RPS3_ERR_WORKSPACE,
    ] {
        assert!(
            seen.get(&status).copied().unwrap_or(0) > 20,
            "status {status} reached rarely: {seen:?}"
        );
    }
    for key in ["limits.leg_length", "limits.det_ja_ratio"] {
        assert!(
            workspace_keys.get(key).copied().unwrap_or(0) > 20,
            "{key} named rarely: {workspace_keys:?}"
        );
    }
    assert!(
        seen_validation.get(&false).copied().unwrap_or(0) > 1000,
        "invalid sets reached rarely: {seen_validation:?}"
    );
    for status in [RPS3_OK, RPS3_ERR_INVALID_PARAMS] {
        assert!(
            seen_hydraulics.get(&status).copied().unwrap_or(0) > 100,
            "hydraulics status {status} reached rarely: {seen_hydraulics:?}"
        );
    }
    println!("statuses: {seen:?}; workspace refusals by limit: {workspace_keys:?}; valid sets: {seen_validation:?}; hydraulics: {seen_hydraulics:?}");
}
