//! `suspension-workbench` opens the workbench; `suspension-workbench PROJECT.ron` opens a
//! file in it; any other arguments go to the command line interface.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let gui = match args.as_slice() {
        [] => Some(None),
        [one] if one.to_ascii_lowercase().ends_with(".ron") => Some(Some(std::path::PathBuf::from(one))),
        _ => None,
    };
    match gui {
        Some(path) => {
            if let Err(e) = suspension_workbench::app::run_native(path) {
                eprintln!("suspension-workbench: could not start the window: {e}");
                std::process::exit(1);
            }
        }
        None => std::process::exit(cli(&args)),
    }
}

/// The command line is written on the engine side; until it lands, print usage.
fn cli(args: &[String]) -> i32 {
    eprintln!(
        "usage: suspension-workbench [PROJECT.ron]\n\
         \n\
         Without arguments, or with one .ron project file, the workbench window opens.\n\
         The command line interface is not available in this build (arguments: {}).",
        args.join(" ")
    );
    2
}
