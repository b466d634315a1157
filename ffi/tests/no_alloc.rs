//! The evaluation functions allocate nothing (issue 4): a counting global allocator sees no
//! allocation during any of them, on success and on every error path.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_int;

use rps3::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialised thread-local
// without destructor, so touching it cannot allocate or recurse.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn evaluation_allocates_nothing() {
    let mut p = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut p) }, RPS3_OK);
    let mut bad = p;
    bad.platform.mass = -1.0;
    let singular = [0.086 - 0.416 * 0.101868 / 1.729312, 0.0, 0.0];
    // (q, qd, qdd, parameters, expected status)
    type Case<'a> = ([f64; 3], [f64; 3], [f64; 3], &'a rps3_params, c_int);
    let cases: [Case; 5] = [
        (
            [0.516, 0.01, 0.03],
            [0.0, 0.03, 0.0],
            [0.0, 0.0, -0.03],
            &p,
            RPS3_OK,
        ),
        (
            [f64::NAN, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            &p,
            RPS3_ERR_NON_FINITE_INPUT,
        ),
        (singular, [0.0; 3], [0.0; 3], &p, RPS3_ERR_SINGULAR_POSE),
        (
            [0.516, 0.0, 0.0],
            [0.0, 1e160, 0.0],
            [0.0; 3],
            &p,
            RPS3_ERR_NON_FINITE_OUTPUT,
        ),
        (
            [0.516, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            &bad,
            RPS3_ERR_INVALID_PARAMS,
        ),
    ];
    for (q, qd, qdd, params, want) in cases {
        let (mut f, mut out, mut qdd_out) = ([0.0; 3], rps3_output::default(), [0.0; 3]);
        let mut statuses = [0; 3];
        let n = allocations_in(|| unsafe {
            statuses[0] = rps3_inverse_dynamics(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                f.as_mut_ptr(),
            );
            statuses[1] =
                rps3_inverse_dynamics_full(params, q.as_ptr(), qd.as_ptr(), qdd.as_ptr(), &mut out);
            statuses[2] = rps3_forward_dynamics(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                f.as_ptr(),
                qdd_out.as_mut_ptr(),
            );
        });
        assert_eq!(statuses[0], want, "{q:?} {qd:?}");
        assert_eq!(statuses[1], want, "{q:?} {qd:?}");
        assert_eq!(
            n, 0,
            "{n} allocations evaluating {q:?} {qd:?} (status {want})"
        );
    }

    let states: Vec<f64> = (0..100)
        .flat_map(|k| [0.5, 0.0005 * k as f64, 0.03, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0])
        .collect();
    let mut forces = vec![0.0; 300];
    let mut first_failed = 0usize;
    let n = allocations_in(|| unsafe {
        let status = rps3_inverse_dynamics_batch(
            &p,
            100,
            states.as_ptr(),
            forces.as_mut_ptr(),
            &mut first_failed,
        );
        assert_eq!(status, RPS3_OK);
    });
    assert_eq!(first_failed, 100);
    assert_eq!(n, 0, "{n} allocations in a batch of 100");
    // The counter does count: the parameter file reader allocates.
    assert!(allocations_in(|| drop(vec![1u8; 16])) > 0);
}
