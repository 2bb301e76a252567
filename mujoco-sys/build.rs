//! Generates bindings to the system MuJoCo 2.2 with bindgen.
//!
//! `MUJOCO_INCLUDE_DIR` (the directory holding `mujoco/mujoco.h`) and `MUJOCO_LIB_DIR`
//! override the system paths. A missing header or libclang fails with one line that names
//! the Debian packages to install.
use std::env;
use std::path::PathBuf;

const INSTALL_HINT: &str =
    "install MuJoCo 2.2 and libclang: `apt-get install libmujoco-dev libclang-dev` \
     (or set MUJOCO_INCLUDE_DIR / MUJOCO_LIB_DIR)";

fn main() {
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");

    let include_dir = env::var_os("MUJOCO_INCLUDE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/include"));
    let header = include_dir.join("mujoco").join("mujoco.h");
    if !header.is_file() {
        fail(&format!(
            "MuJoCo header {} not found; {INSTALL_HINT}",
            header.display()
        ));
    }
    println!("cargo:rerun-if-changed={}", header.display());

    if let Some(lib_dir) = env::var_os("MUJOCO_LIB_DIR") {
        println!(
            "cargo:rustc-link-search=native={}",
            PathBuf::from(lib_dir).display()
        );
    }
    println!("cargo:rustc-link-lib=dylib=mujoco");
    // Downstream build scripts (the C guard) read this as DEP_MUJOCO_INCLUDE.
    println!("cargo:include={}", include_dir.display());

    let version = header_version(&header);
    if version / 10 != 22 {
        fail(&format!(
            "MuJoCo header {} is version {version}, this crate binds 2.2.x; {INSTALL_HINT}",
            header.display()
        ));
    }

    let bindings = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header(header.to_string_lossy())
            .clang_arg(format!("-I{}", include_dir.display()))
            // Without the allowlist math.h constants collide (FP_NAN, ...).
            .allowlist_function("mj.*")
            .allowlist_type("mj.*")
            .allowlist_var("mj.*")
            .derive_default(false)
            .layout_tests(false)
            .generate()
    });
    let bindings = match bindings {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(&format!(
            "bindgen failed on {}: {e}; {INSTALL_HINT}",
            header.display()
        )),
        Err(_) => fail(&format!(
            "bindgen could not run (libclang missing?); {INSTALL_HINT}"
        )),
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("OUT_DIR is writable");
}

/// Reads `#define mjVERSION_HEADER N` from the header.
fn header_version(header: &std::path::Path) -> u32 {
    let text = std::fs::read_to_string(header)
        .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", header.display())));
    text.lines()
        .find_map(|l| l.trim().strip_prefix("#define mjVERSION_HEADER"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| {
            fail(&format!(
                "no mjVERSION_HEADER in {}; {INSTALL_HINT}",
                header.display()
            ))
        })
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    println!("cargo:warning={msg}");
    std::process::exit(1);
}
