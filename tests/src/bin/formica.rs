//! The `formica` command: see `formica --help`.

fn main() -> std::process::ExitCode {
    formica_headless::cli::main()
}
