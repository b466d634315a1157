//! Proc-macro front of rps3-codegen: expands the symbolic model into flat Rust kernels.
//!
//! The macro is only parse -> expand -> `to_compile_error()`; the model, the passes and
//! the Rust emitter are rps3-codegen's, the same code that `rpsgen emit rust` runs.
//!
//! ```
//! rps3_codegen_macro::kernels!(math = std, kernels = [inverse]);
//! // inverse_kernel(p: &[f64; 45], s: &[f64; 9], out: &mut [f64; 17]) is now defined;
//! // `kernels = [inverse, forward]` (the default) adds
//! // forward_kernel(p: &[f64; 45], q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3], out: &mut [f64; 20]).
//! // The paper's parameters (MODEL.md section 8) in the flat layout, at t = 0.
//! let p = [
//!     0.0, 0.0, -9.81, 1821.55, 3760.0, 0.0, 0.0, 0.0, 840.0, -1070.0, 0.0, -1070.0, 3027.0,
//!     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.32, 0.17, 0.048, 0.0028, 2.52, 0.141, 0.02, 0.0004,
//!     0.0, -2.1, 1.336, 0.0, -2.1, 1.25, -0.208, 2.135, 0.03, -0.208, 2.057, -0.056,
//!     0.208, 2.135, 0.03, 0.208, 2.057, -0.056,
//! ];
//! let s = [0.516, 0.0, 0.03, 0.0, 0.03, 0.0, 0.0, 0.0, -0.03];
//! let mut out = [0.0; 17];
//! inverse_kernel(&p, &s, &mut out);
//! assert!((out[0] - 8603.855443215).abs() < 1e-6); // MODEL.md section 9
//! ```

use proc_macro::TokenStream;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{bracketed, Ident, Token};

use rps3_codegen::emit::lanes::write_lane_items;
use rps3_codegen::emit::rust::{write_items, Math};
use rps3_codegen::model;

/// Expands into the flat kernel functions `<name>_kernel`.
///
/// Arguments (all optional, comma separated):
/// - `math = std | libm`: where sqrt comes from (`libm` for `no_std`); default `std`. The
///   sine and cosine are `rps3_trig::sincos` (`no_std` either way), so the expanding crate
///   depends on rps3-trig.
/// - `kernels = [inverse, forward]`: which kernels; default all.
/// - `lanes = L` (an integer literal, 2 to 16): instead of the scalar kernels, their lane
///   forms `<name>_kernel_x<L>`, which evaluate `L` states at once (structure of arrays:
///   the parameters are shared, every other array is `[[f64; L]; N]`), for batches.
#[proc_macro]
pub fn kernels(input: TokenStream) -> TokenStream {
    match syn::parse::<Args>(input).and_then(expand) {
        Ok(ts) => ts.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

struct Args {
    math: Math,
    kernels: Vec<String>,
    lanes: Option<usize>,
}

enum Arg {
    Math(Ident, Math),
    Kernels(Ident, Vec<String>),
    Lanes(Ident, usize),
}

/// The lane counts `lanes = L` accepts: at least two (one lane is the scalar kernel), at
/// most 16 (wider arrays only add register pressure on any current machine).
const LANES: std::ops::RangeInclusive<usize> = 2..=16;

const KERNEL_NAMES: [&str; 13] = [
    "inverse",
    "forward",
    "design",
    "jacobians",
    "linearize",
    "design_tangent",
    "forward_tangent",
    "inverse_prepare",
    "inverse_prepared",
    "forward_prepare",
    "forward_prepared",
    "design_prepare",
    "design_prepared",
];

impl Parse for Arg {
    fn parse(input: ParseStream) -> syn::Result<Arg> {
        let key: Ident = input.parse()?;
        input.parse::<Token![=]>()?;
        match key.to_string().as_str() {
            "math" => {
                let v: Ident = input.parse()?;
                let math = match v.to_string().as_str() {
                    "std" => Math::Std,
                    "libm" => Math::Libm,
                    other => {
                        return Err(syn::Error::new(
                            v.span(),
                            format!("unknown math `{other}`: expected `std` or `libm`"),
                        ))
                    }
                };
                Ok(Arg::Math(key, math))
            }
            "kernels" => {
                let content;
                bracketed!(content in input);
                let names = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
                let mut out = Vec::new();
                for n in names {
                    let s = n.to_string();
                    if !KERNEL_NAMES.contains(&s.as_str()) {
                        return Err(syn::Error::new(
                            n.span(),
                            format!(
                                "unknown kernel `{s}`: expected one of {}",
                                KERNEL_NAMES.join(", ")
                            ),
                        ));
                    }
                    if out.contains(&s) {
                        return Err(syn::Error::new(
                            n.span(),
                            format!("kernel `{s}` is listed twice"),
                        ));
                    }
                    out.push(s);
                }
                if out.is_empty() {
                    return Err(syn::Error::new(key.span(), "`kernels` lists no kernel"));
                }
                Ok(Arg::Kernels(key, out))
            }
            "lanes" => {
                let v: syn::LitInt = input.parse()?;
                let n = v.base10_parse::<usize>().ok().filter(|n| LANES.contains(n));
                match n {
                    Some(n) => Ok(Arg::Lanes(key, n)),
                    None => Err(syn::Error::new(
                        v.span(),
                        format!(
                            "invalid lane count `{v}`: expected an integer from {} to {}",
                            LANES.start(),
                            LANES.end()
                        ),
                    )),
                }
            }
            other => Err(syn::Error::new(
                key.span(),
                format!("unknown argument `{other}`: expected `math`, `kernels` or `lanes`"),
            )),
        }
    }
}

impl Parse for Args {
    fn parse(input: ParseStream) -> syn::Result<Args> {
        let list = Punctuated::<Arg, Token![,]>::parse_terminated(input)?;
        let mut math: Option<Math> = None;
        let mut kernels: Option<Vec<String>> = None;
        let mut lanes: Option<usize> = None;
        for arg in list {
            match arg {
                Arg::Math(key, m) => {
                    if math.replace(m).is_some() {
                        return Err(syn::Error::new(key.span(), "`math` is given twice"));
                    }
                }
                Arg::Kernels(key, k) => {
                    if kernels.replace(k).is_some() {
                        return Err(syn::Error::new(key.span(), "`kernels` is given twice"));
                    }
                }
                Arg::Lanes(key, n) => {
                    if lanes.replace(n).is_some() {
                        return Err(syn::Error::new(key.span(), "`lanes` is given twice"));
                    }
                }
            }
        }
        Ok(Args {
            math: math.unwrap_or(Math::Std),
            kernels: kernels
                .unwrap_or_else(|| KERNEL_NAMES.iter().map(|s| s.to_string()).collect()),
            lanes,
        })
    }
}

fn expand(args: Args) -> syn::Result<proc_macro2::TokenStream> {
    let kernels: Vec<_> = model::all_kernels()
        .into_iter()
        .filter(|k| args.kernels.contains(&k.name))
        .collect();
    let mut src = String::new();
    match args.lanes {
        None => write_items(&kernels, args.math, &mut src),
        Some(n) => write_lane_items(&kernels, args.math, n, &mut src),
    }
    .map_err(|_| {
        syn::Error::new(
            proc_macro2::Span::call_site(),
            "rps3-codegen: formatting failed",
        )
    })?;
    src.parse::<proc_macro2::TokenStream>().map_err(|e| {
        syn::Error::new(
            proc_macro2::Span::call_site(),
            format!("rps3-codegen emitted invalid Rust: {e}"),
        )
    })
}
