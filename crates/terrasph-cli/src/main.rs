//! The `terrasph` program: a thin wrapper over [`terrasph_cli::main_with_args`].

fn main() -> std::process::ExitCode {
    terrasph_cli::main_with_args(std::env::args_os())
}
