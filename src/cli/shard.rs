//! A run split over machines: `run --shard K/N` computes only part K of N disjoint parts of
//! the run's job plan and writes their outputs to its folder; `merge` checks that a set of
//! such folders holds every part of one plan exactly once and writes from them the files
//! one run of the whole plan writes — the same bytes, `timings.json` (the wall times, the
//! machine) aside.
//!
//! The plan and its parts are the engine's (`suspension_engine::shard`).
//!
//! A shard's folder holds `shard.ron` (the format marker, the program version, the project
//! as it ran, the analyses, K and N, the plan's hash, every job output of the part, a
//! checksum of the outputs; written last), the part files of its time-series jobs (the rows
//! a run streams, [`PartFiles`]) and `timings.json`. The merge re-plans the project, checks
//! each shard holds exactly the outputs of its part, inserts them all into one
//! [`ResultStore`](suspension_engine::pipeline::ResultStore), assembles and writes through
//! the same code as `run`.
//!
//! Nothing here knows what a job computes: any plan is partitioned and any job output is
//! stored, so analyses added to the plan need no change here.

use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::cli::console::tell;
use crate::cli::finish;
use crate::cli::load::{EXIT_OK, bad_input};
use crate::cli::outdir::{OutDir, PartFiles};
use suspension_engine::pipeline::Analysis;
use suspension_engine::pipeline::{Job, JobOutput, ResultKind};
use suspension_engine::project::{self, Project};
use suspension_engine::runner::{self, Progress};
use suspension_engine::shard::{JobId, MAX_SHARDS, Shard, job_id, output_id, plan_run};

/// The file of a shard's outputs in its folder.
pub const SHARD_FILE: &str = "shard.ron";

/// The first field of every shard file.
const FORMAT: &str = "suspension-workbench shard";
/// The layout of the shard file; a merge reads only its own.
const FORMAT_VERSION: u32 = 3;

/// The shard file.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct ShardFile {
    /// [`FORMAT`].
    pub(crate) format: String,
    /// [`FORMAT_VERSION`].
    pub(crate) format_version: u32,
    /// The version of the program that wrote it (a merge takes only its own).
    pub(crate) program_version: String,
    /// K and N.
    pub(crate) shard: usize,
    pub(crate) of: usize,
    /// The analyses run, by id, in the order given.
    pub(crate) analyses: Vec<String>,
    /// [`plan_hash`](suspension_engine::shard::plan_hash) (16 hex digits) and the number of
    /// jobs of the whole plan.
    pub(crate) plan_hash: String,
    pub(crate) plan_jobs: usize,
    /// The project as it ran (its budget in its settings), as RON text.
    pub(crate) project: String,
    /// The folder the project's relative paths (its measured profiles) start from, as the
    /// part ran; the merge reads the profiles from there.
    #[serde(default)]
    pub(crate) project_dir: Option<String>,
    /// The time-series part files of this part in the folder: name, length in bytes and
    /// CRC-32 of the bytes ([`part_checksum`]).
    pub(crate) parts: Vec<(String, u64, String)>,
    /// FNV-1a (16 hex digits) of the outputs as compact RON.
    pub(crate) outputs_fnv1a: String,
    /// Every job output of this part, by job.
    pub(crate) outputs: Vec<JobOutput>,
}

/// The fields read before the rest, so another format is told as such.
#[derive(Deserialize)]
struct ShardHeader {
    pub(crate) format: String,
    pub(crate) format_version: u32,
    pub(crate) program_version: String,
}

/// The CRC-32 of a part file's bytes, 8 hex digits (any changed digit changes it).
pub(crate) fn part_checksum(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut f = std::fs::File::open(path).map_err(err)?;
    let mut hasher = crc32fast::Hasher::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = f.read(&mut buf).map_err(err)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(format!("{:08x}", hasher.finalize()))
}

fn outputs_checksum(outputs: &[JobOutput]) -> Result<String, String> {
    ron::ser::to_string(outputs)
        .map(|text| {
            format!(
                "{:016x}",
                suspension_engine::pipeline::keys::fnv1a(text.as_bytes())
            )
        })
        .map_err(|e| format!("cannot write the outputs: {e}"))
}

impl ShardFile {
    pub(crate) fn to_text(&self) -> Result<String, String> {
        // One line per field and per output.
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .depth_limit(2);
        ron::ser::to_string_pretty(self, config)
            .map(|t| t + "\n")
            .map_err(|e| format!("cannot write the shard file: {e}"))
    }

    /// Read `dir`'s shard file: its format and version checked, its outputs against their
    /// checksum. Errors name the file.
    pub(crate) fn read(dir: &Path) -> Result<ShardFile, String> {
        let path = dir.join(SHARD_FILE);
        let shown = path.display();
        if !dir.is_dir() {
            return Err(format!(
                "{}: is not a folder (give the folders `run --shard K/N` wrote)",
                dir.display()
            ));
        }
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(format!(
                    "{}: holds no {SHARD_FILE}: not the folder of a complete `run --shard K/N`",
                    dir.display()
                ));
            }
            Err(e) => return Err(format!("{shown}: {e}")),
        };
        let text = String::from_utf8(bytes).map_err(|e| {
            format!(
                "{shown}: not a shard file (not UTF-8 text: invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )
        })?;
        let header: ShardHeader = ron::from_str(&text)
            .map_err(|e| format!("{shown}: not a shard file, or damaged ({e})"))?;
        if header.format != FORMAT {
            return Err(format!(
                "{shown}: not a shard file (its format is '{}')",
                header.format
            ));
        }
        if header.format_version != FORMAT_VERSION {
            return Err(format!(
                "{shown}: shard file format {} (written by suspension-workbench {}); this \
                 program reads format {FORMAT_VERSION}",
                header.format_version, header.program_version
            ));
        }
        let version = env!("CARGO_PKG_VERSION");
        if header.program_version != version {
            return Err(format!(
                "{shown}: written by suspension-workbench {}, this is {version}; every shard \
                 of a run and its merge must be the same version",
                header.program_version
            ));
        }
        let file: ShardFile =
            ron::from_str(&text).map_err(|e| format!("{shown}: damaged ({e})"))?;
        if outputs_checksum(&file.outputs)? != file.outputs_fnv1a {
            return Err(format!(
                "{shown}: damaged (its outputs do not match their checksum)"
            ));
        }
        if !(1..=file.of).contains(&file.shard) || file.of > MAX_SHARDS {
            return Err(format!(
                "{shown}: damaged (shard {} of {})",
                file.shard, file.of
            ));
        }
        Ok(file)
    }
}

/// The part of `project`'s run `run --shard` asked for, into `out` (prepared); the exit
/// status.
pub(crate) fn run_shard(
    project: &Project,
    project_path: &Path,
    analyses: &[Analysis],
    shard: Shard,
    out: OutDir,
    shown: &Path,
) -> i32 {
    let started = Instant::now();
    let origin = project_path.display().to_string();
    let planned = match plan_run(project, analyses, shard.n) {
        Ok(p) => p,
        Err(e) => return bad_input(&format!("{origin}: {e}")),
    };
    let mine: HashSet<JobId> = planned
        .jobs
        .iter()
        .zip(&planned.part)
        .filter(|(_, p)| **p + 1 == shard.k)
        .map(|(j, _)| job_id(j))
        .collect();
    let series = finish::series_files(project, analyses);
    let kinds: Vec<ResultKind> = series.iter().map(|s| s.0).collect();
    let parts = PartFiles::new(out.staging(), project, &kinds);
    let sink_for = |job: &Job| parts.sink_for(job);
    let report = |p: &Progress| {
        if p.done == p.total {
            finish::report_done(p, started);
        }
    };
    let cancel = AtomicBool::new(false);
    let select = |j: &Job| mine.contains(&job_id(j));
    let ran = match runner::run_part_to(
        project,
        analyses,
        &select,
        Some(&sink_for),
        &report,
        &cancel,
    ) {
        Ok(r) => r,
        Err(e) => return finish::run_failed(&origin, e),
    };
    // Whether every number is finite is checked on the whole assembly: by the merge.
    let written = (|| {
        let mut outputs = ran.outputs;
        outputs.sort_by_key(output_id);
        let mut part_files = Vec::new();
        for j in planned
            .jobs
            .iter()
            .filter(|j| select(j) && parts.has_part(j.key))
        {
            let name = PartFiles::part_name(j.key);
            let path = out.staging().join(&name);
            let len = std::fs::metadata(&path)
                .map_err(|e| format!("{}: {e}", path.display()))?
                .len();
            part_files.push((name, len, part_checksum(&path)?));
        }
        part_files.sort();
        let text = project::try_to_ron_string(project)
            .map_err(|e| format!("{origin}: cannot write the project: {e}"))?;
        let file = ShardFile {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            shard: shard.k,
            of: shard.n,
            analyses: analyses.iter().map(|a| a.id().to_string()).collect(),
            plan_hash: format!("{:016x}", planned.hash),
            plan_jobs: planned.jobs.len(),
            project: text,
            project_dir: project.settings.base_dir.0.as_ref().map(|d| {
                d.canonicalize()
                    .unwrap_or_else(|_| d.clone())
                    .display()
                    .to_string()
            }),
            parts: part_files,
            outputs_fnv1a: outputs_checksum(&outputs)?,
            outputs,
        };
        let mut timings = finish::timings_json(started, &ran.timings);
        timings.insert("project_file".into(), origin.clone().into());
        timings.insert("shard".into(), format!("{}/{}", shard.k, shard.n).into());
        timings.insert("jobs".into(), mine.len().into());
        let timings = serde_json::to_string_pretty(&timings).unwrap_or_default() + "\n";
        out.write("timings.json", timings.as_bytes())?;
        out.write(SHARD_FILE, file.to_text()?.as_bytes())?;
        out.commit()
    })();
    match written {
        Ok(()) => {
            tell!(
                "wrote shard {} of {} ({} of the plan's {} jobs) to {} in {:.2} s",
                shard.k,
                shard.n,
                mine.len(),
                planned.jobs.len(),
                shown.display(),
                started.elapsed().as_secs_f64()
            );
            EXIT_OK
        }
        Err(e) => {
            tell!("error: {e}");
            crate::cli::load::EXIT_FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use suspension_engine::analysis::{FrPoint, NoiseOutcome};
    use suspension_engine::pipeline::{Output, ResultKey};

    #[test]
    fn job_outputs_round_trip_exactly_through_the_shard_format() {
        let awkward = [
            0.1,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -1.234_567_890_123_456_7e-300,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        let point = |x: f64| FrPoint {
            f_hz: x,
            variance_gain: [x; 4],
            first_harmonic: [x, 1.0, 2.0, 3.0],
            phase_rad: [-x; 4],
        };
        let key = |kind, hash| ResultKey { kind, hash };
        let mut outputs: Vec<JobOutput> = awkward
            .iter()
            .enumerate()
            .map(|(slot, &x)| JobOutput {
                key: key(ResultKind::Alg1, u64::MAX - slot as u64),
                variant: Some("a \"quoted\" name, with\nnewline".into()),
                output: Output::Alg1Point {
                    slot,
                    point: point(x),
                    half: None,
                },
            })
            .collect();
        outputs.push(JobOutput {
            key: key(ResultKind::Tradeoff, 7),
            variant: None,
            output: Output::TradeoffPoint {
                slot: 2,
                points: awkward.iter().map(|&x| point(x)).collect::<Vec<_>>().into(),
            },
        });
        let summary = suspension_engine::analysis::TimeSummary {
            peak: [f64::INFINITY; 5],
            rms: [0.1; 5],
            window_s: 1.0,
            min_fn_n: f64::NEG_INFINITY,
            lift_off_s: 0.0,
            end_stop_s: 0.0,
            zdef_min_m: -0.0,
            zdef_max_m: 1e300,
            run_s: 1.0,
            comfort: suspension_engine::analysis::weighting::ComfortMeter::new(1e-3).finish(),
            tire_load_rms_ratio: 0.2,
            low_load_s: 0.0,
            pitch: None,
        };
        let mut o = NoiseOutcome {
            test: suspension_engine::analysis::TimeTest {
                series: Default::default(),
                summary,
                other: None,
                corner: None,
            },
            alg2: Default::default(),
            psd: Default::default(),
            energy_zdd: f64::NAN,
            energy_wzdd: 1.0 / 7.0,
            energy_zdeft: 5e-324,
            other: None,
        };
        o.alg2.f_hz = awkward.to_vec();
        o.psd.road = awkward.to_vec();
        o.test.series.t_s = awkward.to_vec();
        outputs.push(JobOutput {
            key: key(ResultKind::Iso(3), 9),
            variant: Some("v".into()),
            output: Output::Iso {
                test: "class C".into(),
                outcome: Arc::new(o),
            },
        });
        let file = ShardFile {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            shard: 1,
            of: 1,
            analyses: vec!["alg1".into()],
            plan_hash: "0".into(),
            plan_jobs: 0,
            project: "(\n    name: \"x\",\n)\n".into(),
            project_dir: Some("/a folder".into()),
            parts: vec![],
            outputs_fnv1a: outputs_checksum(&outputs).unwrap_or_default(),
            outputs,
        };
        let text = file.to_text().unwrap_or_default();
        let back: ShardFile = ron::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        // Bit for bit (NaN included): the debug form of f64 is exact, so compare it, and
        // the checksum re-computed from what was read.
        assert_eq!(format!("{:?}", back.outputs), format!("{:?}", file.outputs));
        assert_eq!(
            outputs_checksum(&back.outputs),
            Ok(file.outputs_fnv1a.clone())
        );
        let bits = |v: &[JobOutput]| -> Vec<u64> {
            v.iter()
                .filter_map(|o| match &o.output {
                    Output::Alg1Point { point, .. } => Some(point.f_hz.to_bits()),
                    _ => None,
                })
                .collect()
        };
        let expected: Vec<u64> = awkward.iter().map(|x| x.to_bits()).collect();
        // NaN's payload is not kept, its sign is.
        let canonical = |b: &[u64]| -> Vec<u64> {
            b.iter()
                .map(|&b| {
                    let x = f64::from_bits(b);
                    if x.is_nan() {
                        (if x.is_sign_negative() {
                            -f64::NAN
                        } else {
                            f64::NAN
                        })
                        .to_bits()
                    } else {
                        b
                    }
                })
                .collect()
        };
        assert_eq!(canonical(&bits(&back.outputs)), canonical(&expected));
        assert_eq!(back.project, file.project);
    }
}
