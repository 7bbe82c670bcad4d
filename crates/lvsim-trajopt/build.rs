//! Finds IPOPT (Debian: `coinor-libipopt-dev`, which ships `ipopt.pc`) through pkg-config and
//! links it. `scripts/setup.sh` installs the package when it is missing.
//!
//! Also compiles `csrc/pardiso_shim.c` into the shared object `libpardiso.so` (in `OUT_DIR`),
//! which `linsolve` embeds and loads at run time so that IPOPT's Pardiso loader reaches lvsim's
//! own sparse solver (see `src/linsolve.rs`).
fn main() {
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");
    build_pardiso_shim();
    match pkg_config::Config::new()
        .atleast_version("3.11")
        .probe("ipopt")
    {
        Ok(lib) => {
            for p in &lib.include_paths {
                println!("cargo:include={}", p.display());
            }
        }
        Err(e) => {
            println!(
                "cargo:warning=IPOPT not found by pkg-config ({e}); run `bash scripts/setup.sh` \
                 (installs coinor-libipopt-dev) or set PKG_CONFIG_PATH to the directory of ipopt.pc"
            );
            std::process::exit(1);
        }
    }
}

/// `csrc/pardiso_shim.c` → `$OUT_DIR/libpardiso.so` with SONAME `libpardiso.so`, by the C
/// compiler the `cc` crate finds (the one Rust links with).
fn build_pardiso_shim() {
    let src = "csrc/pardiso_shim.c";
    println!("cargo:rerun-if-changed={src}");
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap_or_else(|_| {
        println!("cargo:warning=OUT_DIR not set");
        std::process::exit(1)
    }))
    .join("libpardiso.so");
    let compiler = cc::Build::new().opt_level(2).get_compiler();
    let status = compiler
        .to_command()
        .args(["-shared", "-fPIC", "-Wl,-soname,libpardiso.so", "-o"])
        .arg(&out)
        .arg(src)
        .status();
    match status {
        Ok(s) if s.success() => {}
        other => {
            println!("cargo:warning=compiling {src} into a shared object failed: {other:?}");
            std::process::exit(1);
        }
    }
}
