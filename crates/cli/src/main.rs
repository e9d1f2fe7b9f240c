//! `mps`: motion path synthesis from the command line.
//!
//! This binary is glue: it parses flags ([`args`]), calls the library crates, prints, draws
//! progress bars and decides exit codes. Exit codes: 0 success, 1 ran correctly but found
//! no result, 2 bad input or usage. Every failure is one `error:` line on stderr.

mod args;
mod cmd;
mod failure;
mod progress;

use clap::Parser;
use failure::Failure;
use std::io::Write;

fn main() {
    let cli = match args::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // Help and version go to stdout with exit 0; usage errors exit 2.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let code = match cmd::run(cli) {
        Ok(()) => 0,
        Err(Failure::NoResult(msg)) => {
            report(&msg);
            1
        }
        Err(Failure::BadInput(msg)) => {
            report(&msg);
            2
        }
        Err(Failure::BrokenPipe) => 0,
    };
    std::process::exit(code);
}

fn report(msg: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "error: {msg}");
}
