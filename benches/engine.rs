//! `cargo bench`: the same figures as `suspension-workbench bench`.
fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let args: Vec<String> = if quick {
        vec!["--quick".into()]
    } else {
        Vec::new()
    };
    std::process::exit(suspension_workbench::bench::cmd_bench(&args));
}
