//! `cargo bench --bench long_duration`: peak memory and wall time of the command line
//! against the simulated duration of the time tests (one passive and one skyhook variant of
//! the book study). The time series are streamed to disk, so the peak memory stays flat
//! while the output grows with the duration. Each run is a fresh process; its peak memory
//! is the one it reports in timings.json.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use suspension_engine::project::{examples, save_file};

const BIN: &str = env!("CARGO_BIN_EXE_suspension-workbench");

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("tempdir: {e}");
            std::process::exit(1);
        }
    };
    let durations: &[f64] = if quick {
        &[30.0, 120.0]
    } else {
        &[60.0, 300.0, 900.0, 1800.0]
    };
    println!("test   duration_s   rows_written   output_MB   wall_s   peak_memory_MB");
    for (test, only) in [("noise", "noise"), ("bump", "bump")] {
        // A bump test may last at most 600 s.
        let mut ds: Vec<f64> = durations
            .iter()
            .map(|&d| if test == "bump" { d.min(600.0) } else { d })
            .collect();
        ds.dedup();
        for d in ds {
            let mut p = examples::default_project();
            p.variants
                .retain(|v| v.name == "passive-cnom" || v.name == "skyhook");
            if test == "noise" {
                p.settings.noise.duration_s = d;
            } else {
                p.settings.bump.duration_s = d;
            }
            let path = dir.path().join(format!("{test}-{d}.ron"));
            if let Err(e) = save_file(&p, &path) {
                eprintln!("{e}");
                std::process::exit(1);
            }
            let out = dir.path().join(format!("out-{test}-{d}"));
            let t = Instant::now();
            let status = Command::new(BIN)
                .args([
                    "run",
                    &path.to_string_lossy(),
                    "--out",
                    &out.to_string_lossy(),
                ])
                .args(["--only", only, "--max-output-mb", "100000"])
                .stderr(std::process::Stdio::null())
                .status();
            let wall = t.elapsed().as_secs_f64();
            if !status.is_ok_and(|s| s.success()) {
                eprintln!("{test} {d} s: run failed");
                std::process::exit(1);
            }
            let json: serde_json::Value = std::fs::read_to_string(out.join("timings.json"))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok())
                .unwrap_or_default();
            let csv = out.join(format!("{test}.csv"));
            let bytes = std::fs::metadata(&csv).map(|m| m.len()).unwrap_or(0);
            println!(
                "{test:<6} {d:>10.0} {:>14} {:>11.1} {wall:>8.2} {:>16.1}",
                rows(&csv),
                bytes as f64 / 1e6,
                json["peak_memory_mb"].as_f64().unwrap_or(f64::NAN)
            );
            let _ = std::fs::remove_dir_all(&out);
        }
    }
}

fn rows(path: &Path) -> usize {
    use std::io::{BufRead, BufReader};
    std::fs::File::open(path)
        .map(|f| BufReader::new(f).lines().count().saturating_sub(1))
        .unwrap_or(0)
}
