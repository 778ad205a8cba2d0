//! Links the `primos` command as a position-dependent executable on x86-64 Linux (glibc).
//!
//! A position-independent one is relocated at every start: ~35 000 relocations write 600 KB of
//! pointers (vtables, the editor's and wgpu's tables), ~150 copy-on-write page faults before
//! `main`, about 0.6 ms of the 2.2 ms a `primos --version` takes on the developers' machine.
//! Fixed addresses need none of that. The code itself is unchanged (position-independent code
//! links into a fixed-address executable as it is); the executable alone loses address-space
//! randomisation, which a command that reads files and writes files does not rely on.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let var = |k: &str| std::env::var(k).unwrap_or_default();
    if var("CARGO_CFG_TARGET_OS") == "linux"
        && var("CARGO_CFG_TARGET_ENV") == "gnu"
        && var("CARGO_CFG_TARGET_ARCH") == "x86_64"
    {
        println!("cargo:rustc-link-arg-bin=primos=-no-pie");
    }
}
