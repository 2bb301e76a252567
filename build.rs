//! Compiles the C error guard (`csrc/guard.c`) that keeps MuJoCo's fatal errors from
//! killing the process.
fn main() {
    println!("cargo:rerun-if-changed=csrc/guard.c");
    let include = std::env::var("DEP_MUJOCO_INCLUDE").unwrap_or_else(|_| "/usr/include".into());
    cc::Build::new()
        .file("csrc/guard.c")
        .include(include)
        .flag_if_supported("-std=c11")
        .warnings(true)
        .compile("crrt_guard");
}
