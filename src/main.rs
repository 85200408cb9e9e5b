use clap::Parser;
use granular::cli::{Cli, execute};

fn main() {
    let cli = Cli::parse();
    if let Err(e) = execute(cli) {
        eprintln!("granular: error: {e}");
        std::process::exit(e.exit_code());
    }
}
