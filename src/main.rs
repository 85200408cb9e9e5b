use clap::Parser;
use granular::cli::{Cli, execute};

fn main() {
    restore_default_sigpipe();
    let cli = Cli::parse();
    if let Err(e) = execute(cli) {
        eprintln!("granular: error: {e}");
        std::process::exit(e.exit_code());
    }
}

/// Rust ignores SIGPIPE, so `println!` into a closed pipe (`granular ... |
/// head -1`) panics; with the default action the process ends quietly, as
/// other command-line tools do.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread starts; SIG_DFL is a
    // valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
