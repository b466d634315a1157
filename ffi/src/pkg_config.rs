//! The pkg-config file of the distribution (`lib/pkgconfig/rps3.pc`).

/// The contents of `rps3.pc` for a distribution installed under `prefix`, which holds
/// `include/rps3.h`, `lib/librps3.so` and `lib/librps3.a`, with the file itself at
/// `lib/pkgconfig/rps3.pc`. `prefix` is an absolute path, or `${pcfiledir}/../..` for a
/// folder that may be moved (pkg-config and pkgconf resolve it relative to the file).
///
/// `Libs.private` lists the system libraries that the Rust standard library inside
/// `librps3.a` needs, so that `pkg-config --static --libs rps3` links the static library.
///
/// # Example
/// ```
/// let pc = rps3::pkg_config("/opt/rps3");
/// assert!(pc.contains("prefix=/opt/rps3\n"));
/// assert!(pc.contains("Libs: -L${libdir} -lrps3\n"));
/// let relocatable = rps3::pkg_config("${pcfiledir}/../..");
/// assert!(relocatable.starts_with("prefix=${pcfiledir}/../..\n"));
/// ```
pub fn pkg_config(prefix: &str) -> String {
    format!(
        "prefix={prefix}\n\
         includedir=${{prefix}}/include\n\
         libdir=${{prefix}}/lib\n\
         \n\
         Name: rps3\n\
         Description: 3-RPS parallel robot inverse and forward dynamics (rpsgen C ABI)\n\
         Version: {version}\n\
         Cflags: -I${{includedir}}\n\
         Libs: -L${{libdir}} -lrps3\n\
         Libs.private: {private}\n",
        version = env!("CARGO_PKG_VERSION"),
        private = NATIVE_STATIC_LIBS,
    )
}

/// The system libraries the static librps3 needs: what `rustc --print native-static-libs`
/// reports for a staticlib on this platform, without `-lgcc_s` on Linux. The unwinder that
/// `-lgcc_s` names is linked by the compiler driver itself (gcc and clang add libgcc_s to a
/// dynamic link and libgcc_eh to a `-static` one), and naming it breaks `cc -static` (there
/// is no libgcc_s.a). On glibc 2.34 and later -lutil, -lrt, -lpthread and -ldl are empty;
/// older systems (the 2.17 baseline of the shipped binaries) need them.
#[cfg(target_os = "linux")]
pub const NATIVE_STATIC_LIBS: &str = "-lutil -lrt -lpthread -lm -ldl -lc";
#[cfg(target_os = "macos")]
pub const NATIVE_STATIC_LIBS: &str = "-framework CoreFoundation -liconv -lSystem -lc -lm";
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
pub const NATIVE_STATIC_LIBS: &str = "";
