//! Build script of the `mujoban` package. Its one job: `MUJOBAN_SKIP_GPU_TESTS=1` in the
//! environment of a build sets the `mujoban_skip_gpu_tests` cfg, under which the integration
//! tests that need a graphics adapter are compiled as ignored (tests/render/mod.rs), so the
//! test harness lists and counts them as "ignored" instead of running them.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=MUJOBAN_SKIP_GPU_TESTS");
    println!("cargo::rustc-check-cfg=cfg(mujoban_skip_gpu_tests)");
    if std::env::var_os("MUJOBAN_SKIP_GPU_TESTS").is_some_and(|v| v == "1") {
        println!("cargo::rustc-cfg=mujoban_skip_gpu_tests");
    }
}
