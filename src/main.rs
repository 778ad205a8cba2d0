//! The `primos` command line (SPEC §8) natively; in a browser (built by trunk) the editor.

#![forbid(unsafe_code)]

/// The allocator of the binary only (library users keep their own): mimalloc reuses the memory
/// an editor frame or a fit frees, where glibc's malloc maps a block above 128 KB afresh and
/// clears it again at the next (docs/PERFORMANCE.md has the measurements).
#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
