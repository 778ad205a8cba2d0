//! The `primos` command line (SPEC §8) natively; in a browser (built by trunk) the editor.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    primos::cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {
    primos::app::web::start();
}
