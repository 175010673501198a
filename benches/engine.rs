//! `cargo bench --bench engine`: the program's own `bench` command (the same figures as
//! `suspension-workbench bench`), with this bench's flags passed on.
fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| {
            [
                "--quick",
                "--rk4",
                "--bound",
                "--study",
                "--mr",
                "--figures",
                "--halfcar",
            ]
            .contains(&a.as_str())
        })
        .collect();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspension-workbench"))
        .arg("bench")
        .args(&args)
        .status();
    match status {
        Ok(s) => std::process::exit(s.code().unwrap_or(1)),
        Err(e) => {
            eprintln!("cannot start the program: {e}");
            std::process::exit(1);
        }
    }
}
