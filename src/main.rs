//! The `primos` command line (SPEC §8).

fn main() -> std::process::ExitCode {
    primos::cli::main()
}
