//! `cargo bench`: the same figures as `suspension-workbench bench`.
fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let rk4 = std::env::args().any(|a| a == "--rk4");
    let bound = std::env::args().any(|a| a == "--bound");
    let study = std::env::args().any(|a| a == "--study");
    let mr = std::env::args().any(|a| a == "--mr");
    let figures = std::env::args().any(|a| a == "--figures");
    std::process::exit(suspension_workbench::bench::cmd_bench(
        quick,
        suspension_workbench::bench::Only {
            rk4,
            bound,
            study,
            mr,
            figures,
        },
    ));
}
