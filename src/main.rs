//! `suspension-workbench` opens the workbench on the default project;
//! `suspension-workbench PROJECT.ron` opens a file in it; any other arguments go to the
//! command line interface (`cli`).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let gui = match args.as_slice() {
        [] => Some(None),
        [one] if one.to_ascii_lowercase().ends_with(".ron") => {
            Some(Some(std::path::PathBuf::from(one)))
        }
        _ => None,
    };
    match gui {
        Some(path) => open_window(path),
        None => {
            let code = cli::run(&args);
            ExitCode::from(u8::try_from(code).unwrap_or(1))
        }
    }
}

#[cfg(feature = "gui")]
fn open_window(path: Option<std::path::PathBuf>) -> ExitCode {
    match suspension_window::run_native(path) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("suspension-workbench: could not open the window: {e}");
            ExitCode::from(1)
        }
    }
}

#[cfg(not(feature = "gui"))]
fn open_window(_path: Option<std::path::PathBuf>) -> ExitCode {
    eprintln!(
        "suspension-workbench: built without the window (feature `gui`); use the command \
         line (`suspension-workbench help`)"
    );
    ExitCode::from(2)
}
