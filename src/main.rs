//! The `primos` command line (SPEC §8) natively; in a browser (built by trunk) the editor.

#![forbid(unsafe_code)]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    primos::cli::main()
}

#[cfg(all(target_arch = "wasm32", feature = "editor"))]
fn main() {
    primos::app::launch::web::start();
}

#[cfg(all(target_arch = "wasm32", not(feature = "editor")))]
compile_error!("the browser build of primos is the editor: build it with the `editor` feature");
