//! Safe wrappers of the C rows: the generated C kernel and the two CasADi peers, all compiled
//! by build.rs with the same flags. Each row exists only when its source was there at build
//! time; otherwise [`GENERATED_C_MISSING`] / [`CASADI_ROWS`] say why.
//!
//! This is the only `unsafe` in the crate: calling C. The wrappers take fixed-size arrays,
//! so the lengths the C functions read and write are checked by the types.

/// Why the generated C row is missing (`None` when it was compiled).
pub const GENERATED_C_MISSING: Option<&str> = nonempty(env!("RPS3_C_KERNEL_MISSING"));
/// Why the CasADi row (the chain as written, bench/peer/casadi_chain.py) is missing.
pub const CASADI_MISSING: Option<&str> = nonempty(env!("RPS3_CASADI_PEER_MISSING"));
/// Why the structured CasADi row (bench/peer/casadi_structured.py) is missing.
pub const CASADI_STRUCTURED_MISSING: Option<&str> =
    nonempty(env!("RPS3_CASADI_STRUCTURED_MISSING"));

/// The CasADi rows by their benchmark name, each with why it is missing (`None`: compiled).
pub const CASADI_ROWS: [(&str, Option<&str>); 2] = [
    ("casadi_c", CASADI_MISSING),
    ("casadi_structured_c", CASADI_STRUCTURED_MISSING),
];

const fn nonempty(s: &'static str) -> Option<&'static str> {
    if s.is_empty() {
        None
    } else {
        Some(s)
    }
}

/// The generated C kernel, `generated/c/rps3_kernels.c`.
#[cfg(rps3_c_kernel)]
pub mod generated_c {
    extern "C" {
        fn rps3_kernel_inverse(p: *const f64, s: *const f64, out: *mut f64);
        fn rps3_kernel_forward(
            p: *const f64,
            q: *const f64,
            qd: *const f64,
            force: *const f64,
            out: *mut f64,
        );
    }

    /// `rps3_kernel_inverse(p[45], s[9], out[17])`.
    #[inline]
    pub fn inverse(p: &[f64; 45], s: &[f64; 9], out: &mut [f64; 17]) {
        // SAFETY: the C function reads exactly 45 and 9 doubles and writes 17 (its header's
        // prototype), which the array types guarantee; it keeps no pointer.
        unsafe { rps3_kernel_inverse(p.as_ptr(), s.as_ptr(), out.as_mut_ptr()) }
    }

    /// `rps3_kernel_forward(p[45], q[3], qd[3], force[3], out[20])`.
    #[inline]
    pub fn forward(
        p: &[f64; 45],
        q: &[f64; 3],
        qd: &[f64; 3],
        force: &[f64; 3],
        out: &mut [f64; 20],
    ) {
        // SAFETY: as above: 45, 3, 3, 3 doubles read, 20 written, no pointer kept.
        unsafe {
            rps3_kernel_forward(
                p.as_ptr(),
                q.as_ptr(),
                qd.as_ptr(),
                force.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    }
}

/// The CasADi peers, `target/peer/casadi_peer.c` (bench/peer/casadi_chain.py, the chain as
/// written) and `target/peer/casadi_structured.c` (bench/peer/casadi_structured.py), called
/// the way CasADi's generated code is meant to be called: argument and result pointer arrays
/// and work vectors sized by its `_work` function.
#[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
pub mod casadi {
    type CasadiInt = std::os::raw::c_longlong;
    type Eval = unsafe extern "C" fn(
        *const *const f64,
        *const *mut f64,
        *mut CasadiInt,
        *mut f64,
        i32,
    ) -> i32;
    type Work =
        unsafe extern "C" fn(*mut CasadiInt, *mut CasadiInt, *mut CasadiInt, *mut CasadiInt) -> i32;
    type Count = unsafe extern "C" fn() -> CasadiInt;
    type Sparsity = unsafe extern "C" fn(CasadiInt) -> *const CasadiInt;

    /// The entry points CasADi generates for the function `$name`, declared and collected.
    macro_rules! interface {
        ($name:literal, $eval:ident, $work:ident, $n_in:ident, $n_out:ident, $sp_in:ident, $sp_out:ident) => {{
            extern "C" {
                fn $eval(
                    arg: *const *const f64,
                    res: *const *mut f64,
                    iw: *mut CasadiInt,
                    w: *mut f64,
                    mem: i32,
                ) -> i32;
                fn $work(
                    a: *mut CasadiInt,
                    r: *mut CasadiInt,
                    iw: *mut CasadiInt,
                    w: *mut CasadiInt,
                ) -> i32;
                fn $n_in() -> CasadiInt;
                fn $n_out() -> CasadiInt;
                fn $sp_in(i: CasadiInt) -> *const CasadiInt;
                fn $sp_out(i: CasadiInt) -> *const CasadiInt;
            }
            Interface {
                name: $name,
                eval: $eval,
                work: $work,
                n_in: $n_in,
                n_out: $n_out,
                sp_in: $sp_in,
                sp_out: $sp_out,
            }
        }};
    }

    /// A generated CasADi function that did not have the expected interface.
    #[derive(Debug, Clone, PartialEq, Eq)]
    pub struct InterfaceError(pub String);

    impl std::fmt::Display for InterfaceError {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "CasADi peer: {}", self.0)
        }
    }

    /// One generated function with its work vectors, checked against the dense vector
    /// sizes this crate passes (so the pointers handed to C always cover what it reads).
    struct Function {
        eval: Eval,
        iw: Vec<CasadiInt>,
        w: Vec<f64>,
    }

    /// The entry points CasADi generates for one function `name`.
    struct Interface {
        name: &'static str,
        eval: Eval,
        work: Work,
        n_in: Count,
        n_out: Count,
        sp_in: Sparsity,
        sp_out: Sparsity,
    }

    impl Function {
        fn new(f: Interface, ins: &[usize], outs: &[usize]) -> Result<Function, InterfaceError> {
            let Interface {
                name,
                eval,
                work,
                n_in,
                n_out,
                sp_in,
                sp_out,
            } = f;
            let (mut a, mut r, mut iw, mut w) = (0, 0, 0, 0);
            // SAFETY: the CasADi interface functions take no pointer but the four out-params
            // (valid locals) and return static sparsity patterns, read only within their
            // stated length (nrow, ncol, colind[ncol+1], ...).
            unsafe {
                if work(&mut a, &mut r, &mut iw, &mut w) != 0 {
                    return Err(InterfaceError(format!("{name}_work failed")));
                }
                if n_in() as usize != ins.len() || n_out() as usize != outs.len() {
                    return Err(InterfaceError(format!(
                        "{name} has {} inputs and {} outputs, expected {} and {}",
                        n_in(),
                        n_out(),
                        ins.len(),
                        outs.len()
                    )));
                }
                for (k, &n) in ins.iter().enumerate() {
                    dense_column(name, "input", k, sp_in(k as CasadiInt), n)?;
                }
                for (k, &n) in outs.iter().enumerate() {
                    dense_column(name, "output", k, sp_out(k as CasadiInt), n)?;
                }
            }
            if a as usize > ins.len() || r as usize > outs.len() {
                return Err(InterfaceError(format!(
                    "{name} needs {a} argument and {r} result pointers"
                )));
            }
            Ok(Function {
                eval,
                iw: vec![0; iw as usize],
                w: vec![0.0; w as usize],
            })
        }

        fn call(&mut self, args: &[*const f64], res: &[*mut f64]) {
            // SAFETY: `new` checked that the function takes exactly these many vectors, each
            // dense of the length our callers pass, and that iw/w have the sizes it asked for.
            let status = unsafe {
                (self.eval)(
                    args.as_ptr(),
                    res.as_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
            debug_assert_eq!(status, 0, "a CasADi SX function has no failure path");
        }
    }

    /// Checks that a CasADi sparsity pattern is a dense n x 1 column.
    ///
    /// # Safety
    /// `sp` must be a CasADi compact sparsity pattern: `nrow, ncol, 1` when dense, else
    /// `nrow, ncol, colind[ncol+1] (colind[0] = 0), row[nnz]`.
    unsafe fn dense_column(
        name: &str,
        what: &str,
        k: usize,
        sp: *const CasadiInt,
        n: usize,
    ) -> Result<(), InterfaceError> {
        let (nrow, ncol, flag) = (*sp, *sp.add(1), *sp.add(2));
        let nnz = match (ncol, flag) {
            (_, 1) => nrow * ncol,
            (1, 0) => *sp.add(3),
            _ => -1,
        };
        if nrow as usize != n || ncol != 1 || nnz as usize != n {
            return Err(InterfaceError(format!(
                "{name} {what} {k} is {nrow}x{ncol} with {nnz} nonzeros, expected dense {n}x1 (regenerate with bench/peer/generate.sh)"
            )));
        }
        Ok(())
    }

    /// The inverse and forward function of one formulation, ready to call.
    pub struct Peer {
        inverse: Function,
        forward: Function,
    }

    /// A constructor of one formulation's [`Peer`].
    pub type NewPeer = fn() -> Result<Peer, InterfaceError>;

    /// The compiled CasADi rows: benchmark row name and constructor, as in
    /// [`super::CASADI_ROWS`] (the chain as written first).
    pub fn compiled() -> Vec<(&'static str, NewPeer)> {
        Vec::from([
            #[cfg(rps3_casadi_peer)]
            ("casadi_c", Peer::new as NewPeer),
            #[cfg(rps3_casadi_structured)]
            ("casadi_structured_c", Peer::structured as NewPeer),
        ])
    }

    impl Peer {
        fn from(inverse: Interface, forward: Interface) -> Result<Peer, InterfaceError> {
            Ok(Peer {
                inverse: Function::new(inverse, &[45, 9], &[17])?,
                forward: Function::new(forward, &[45, 3, 3, 3], &[20])?,
            })
        }

        /// The chain as written (`casadi_inverse`, `casadi_forward`): queries the generated
        /// code's interface and allocates its work vectors.
        #[cfg(rps3_casadi_peer)]
        pub fn new() -> Result<Peer, InterfaceError> {
            Peer::from(
                interface!(
                    "casadi_inverse",
                    casadi_inverse,
                    casadi_inverse_work,
                    casadi_inverse_n_in,
                    casadi_inverse_n_out,
                    casadi_inverse_sparsity_in,
                    casadi_inverse_sparsity_out
                ),
                interface!(
                    "casadi_forward",
                    casadi_forward,
                    casadi_forward_work,
                    casadi_forward_n_in,
                    casadi_forward_n_out,
                    casadi_forward_sparsity_in,
                    casadi_forward_sparsity_out
                ),
            )
        }

        /// The structured formulation (`casadi_structured_inverse`, `_forward`).
        #[cfg(rps3_casadi_structured)]
        pub fn structured() -> Result<Peer, InterfaceError> {
            Peer::from(
                interface!(
                    "casadi_structured_inverse",
                    casadi_structured_inverse,
                    casadi_structured_inverse_work,
                    casadi_structured_inverse_n_in,
                    casadi_structured_inverse_n_out,
                    casadi_structured_inverse_sparsity_in,
                    casadi_structured_inverse_sparsity_out
                ),
                interface!(
                    "casadi_structured_forward",
                    casadi_structured_forward,
                    casadi_structured_forward_work,
                    casadi_structured_forward_n_in,
                    casadi_structured_forward_n_out,
                    casadi_structured_forward_sparsity_in,
                    casadi_structured_forward_sparsity_out
                ),
            )
        }

        /// `inverse(p[45], s[9]) -> out[17]`, the layout of the generated inverse kernel.
        #[inline]
        pub fn inverse(&mut self, p: &[f64; 45], s: &[f64; 9], out: &mut [f64; 17]) {
            self.inverse
                .call(&[p.as_ptr(), s.as_ptr()], &[out.as_mut_ptr()]);
        }

        /// `forward(p[45], q[3], qd[3], force[3]) -> out[20]`, the layout of the generated forward kernel.
        #[inline]
        pub fn forward(
            &mut self,
            p: &[f64; 45],
            q: &[f64; 3],
            qd: &[f64; 3],
            force: &[f64; 3],
            out: &mut [f64; 20],
        ) {
            self.forward.call(
                &[p.as_ptr(), q.as_ptr(), qd.as_ptr(), force.as_ptr()],
                &[out.as_mut_ptr()],
            );
        }
    }
}
