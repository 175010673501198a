//! The headless command line: `run` (also one shard of a run: `run --shard K/N`), `merge`
//! (the shards into the files of a whole run, see [`crate::cli::shard`]), `report` (a run written
//! as one HTML file, see [`suspension_print::report`]), `check` and `bench` (arguments parsed by `clap`).
//!
//! Exit status: 0 on success, 2 for bad input (the message goes to stderr and nothing is
//! written), 1 for a failure during the run.
//!
//! Output to a closed pipe (`run … 2>&1 | head -1`) is dropped: the run goes on and its files
//! are still written.

mod args;
mod bench;
mod check;
pub(crate) mod console;
mod figures;
mod finish;
mod load;
mod merge;
pub(crate) mod outdir;
mod run;
mod shard;

use std::ffi::OsString;

use clap::Parser;

use load::{EXIT_BAD_INPUT, EXIT_OK};

use args::{Cli, Command};

/// Run the command line with `args` (program name excluded); returns the exit status.
pub fn run(args: &[String]) -> i32 {
    let argv = std::iter::once(OsString::from("suspension-workbench"))
        .chain(args.iter().map(OsString::from));
    let cli = match Cli::try_parse_from(argv) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                EXIT_BAD_INPUT
            } else {
                EXIT_OK
            };
        }
    };
    match cli.command {
        Command::Run(a) => run::cmd_run(&a),
        Command::Merge(a) => merge::cmd_merge(&a.shards, &a.out),
        Command::Report(a) => figures::cmd_report(&a),
        Command::Check(a) => check::cmd_check(&a),
        Command::Figures(a) => figures::cmd_figures(&a),
        Command::Bench {
            quick,
            rk4,
            bound,
            study,
            mr,
            figures,
            halfcar,
        } => crate::cli::bench::cmd_bench(
            quick,
            crate::cli::bench::Only {
                rk4,
                bound,
                study,
                mr,
                figures,
                halfcar,
            },
        ),
    }
}
