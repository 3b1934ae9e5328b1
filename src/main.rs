//! The `signbot` command line: logging, then the subcommand (the subcommands live in `cli`).

mod cli;

use clap::Parser;

fn main() {
    // Output piped into `head` and closed early ends the program quietly, as for any Unix
    // tool, instead of a panic in `println!`.
    // SAFETY: called first, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // RUST_LOG overrides; DDS internals are chatty at info, so they default to warnings.
    let filter = std::env::var("RUST_LOG")
        .ok()
        .filter(|v| !v.trim().is_empty())
        .unwrap_or_else(|| {
            "info,rustdds=error,ros2_client=warn,ros2_client::distributions=error".into()
        });
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
        .init();
    if let Err(e) = cli::Cli::parse().run() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
