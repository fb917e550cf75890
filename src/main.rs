//! The `hydrac` binary: the command line of [`hydrac::main_with`] with the
//! shipped controllers only.

fn main() -> std::process::ExitCode {
    hydrac::main_with(Vec::new())
}
