//! `cargo bench`: the same figures as `suspension-workbench bench`.
fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    std::process::exit(suspension_workbench::bench::cmd_bench(quick));
}
