//! The `pivot` command line ([`pivot::cli`]).

fn main() -> std::process::ExitCode {
    pivot::cli::main()
}
