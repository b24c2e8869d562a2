use std::process::ExitCode;

fn main() -> ExitCode {
    pathlab::cli::main()
}
