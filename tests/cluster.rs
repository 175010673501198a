//! A run split over processes by the scripts in `assets/cluster/` (the ones the README
//! names), each merged and compared byte for byte with a single run of the same project:
//!
//! - `slurm-submit.sh` on a real single-node Slurm cluster this test starts (its own
//!   `munged`, `slurmctld` and `slurmd`, with a minimal configuration in a temporary
//!   folder) and stops: a job array of three parts and the merge after them (`afterok`);
//! - `parallel-run.sh` with GNU parallel on this machine, a part made to fail first, then
//!   the same line again, which runs only that part (`--resume-failed`) and merges.
//!
//! Each test skips, saying why on one line, where it cannot run (Slurm: not root, or
//! `slurm-wlm` and `munge` not installed; GNU parallel: `parallel` not installed), unless
//! `SW_REQUIRE_CLUSTER=1` (set by `.ci/run`, which installs them), where that is a failure.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{BIN, assert_same_run, exec, files_in, root, save, stderr, tempdir};
use suspension_engine::project::{Project, Study, StudyAxis, StudyValues};

/// A parameter study on the coarse book study: 6 points of skyhook-LA's α, with the
/// project's own analyses, in a few seconds.
fn project() -> Project {
    let mut p = common::small_book();
    p.studies = vec![Study {
        name: "alpha".into(),
        variant: "skyhook-la".into(),
        axes: vec![StudyAxis {
            parameter: "damper.law.alpha".into(),
            values: StudyValues::Linear {
                from: 0.0,
                to: 1.0,
                points: 6,
            },
        }],
        time_indexes: false,
        comfort_weight: 0.5,
    }];
    p
}

/// Skip (a line saying why) or, under `SW_REQUIRE_CLUSTER=1`, fail.
fn skip(what: &str, why: &str) {
    if std::env::var("SW_REQUIRE_CLUSTER").is_ok_and(|v| v == "1") {
        panic!("{what}: cannot run ({why}) and SW_REQUIRE_CLUSTER=1");
    }
    eprintln!("{what}: skipped: {why}");
}

/// Whether `cmd` is on the PATH.
fn have(cmd: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {cmd} >/dev/null")])
        .status()
        .is_ok_and(|s| s.success())
}

/// Run `program args` (in `dir`, with `env`), stdin empty.
fn sh(program: &str, args: &[&str], dir: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(program);
    c.args(args).current_dir(dir).stdin(Stdio::null());
    c.env_remove("RAYON_NUM_THREADS");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output()
        .unwrap_or_else(|e| panic!("cannot start {program}: {e}"))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The PATH with the program's folder first (the scripts call `suspension-workbench`).
fn path_with_program() -> String {
    let dir = Path::new(BIN).parent().expect("the program's folder");
    format!(
        "{}:{}",
        dir.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

fn script(name: &str) -> PathBuf {
    root().join("assets").join("cluster").join(name)
}

/// `run PROJECT --out single` in `dir`.
fn single_run(project: &Path, dir: &Path) -> PathBuf {
    let single = dir.join("single");
    let o = exec(&[
        "run",
        project.to_str().expect("a UTF-8 path"),
        "--out",
        single.to_str().expect("a UTF-8 path"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    single
}

/// The daemons of a test cluster, stopped (SIGTERM, then waited for) when dropped.
struct Daemons {
    pid_files: Vec<PathBuf>,
}

impl Drop for Daemons {
    fn drop(&mut self) {
        for f in self.pid_files.iter().rev() {
            let Some(pid) = std::fs::read_to_string(f)
                .ok()
                .and_then(|t| t.trim().parse::<u32>().ok())
            else {
                continue;
            };
            let _ = Command::new("kill").arg(pid.to_string()).status();
            let gone = Instant::now() + Duration::from_secs(15);
            while Path::new(&format!("/proc/{pid}")).exists() && Instant::now() < gone {
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// Start munged, slurmctld and slurmd for a one-node cluster in `dir`; the path of its
/// configuration file.
fn start_cluster(dir: &Path, daemons: &mut Daemons) -> PathBuf {
    let host = text(&sh("hostname", &["-s"], dir, &[])).trim().to_string();
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Ports of this process's own (two tests in one machine do not collide).
    let port = 17000 + 2 * (std::process::id() % 4000);
    let d = dir.display();
    // munged: its own key (mode 0600), socket and files.
    let key = dir.join("munge.key");
    let o = sh(
        "sh",
        &[
            "-c",
            &format!("umask 077 && head -c 1024 /dev/urandom > {}", key.display()),
        ],
        dir,
        &[],
    );
    assert!(o.status.success(), "munge key: {}", text(&o));
    let socket = dir.join("munge.socket");
    daemons.pid_files.push(dir.join("munged.pid"));
    let o = sh(
        "munged",
        &[
            "--force",
            &format!("--socket={}", socket.display()),
            &format!("--key-file={}", key.display()),
            &format!("--pid-file={d}/munged.pid"),
            &format!("--log-file={d}/munged.log"),
            &format!("--seed-file={d}/munged.seed"),
        ],
        dir,
        &[],
    );
    assert!(o.status.success(), "munged: {}", text(&o));
    for sub in ["state", "spool"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap_or_else(|e| panic!("{e}"));
    }
    let conf = dir.join("slurm.conf");
    let lines = [
        "ClusterName=workbench-test".to_string(),
        // Addresses given, so nothing depends on the host name resolving.
        format!("SlurmctldHost={host}(127.0.0.1)"),
        "SlurmUser=root".into(),
        "SlurmdUser=root".into(),
        format!("SlurmctldPort={port}"),
        format!("SlurmdPort={}", port + 1),
        "AuthType=auth/munge".into(),
        format!("AuthInfo=socket={}", socket.display()),
        format!("StateSaveLocation={d}/state"),
        format!("SlurmdSpoolDir={d}/spool"),
        format!("SlurmctldPidFile={d}/slurmctld.pid"),
        format!("SlurmdPidFile={d}/slurmd.pid"),
        format!("SlurmctldLogFile={d}/slurmctld.log"),
        format!("SlurmdLogFile={d}/slurmd.log"),
        // No cgroups in a container: processes tracked by their parents, no task binding.
        "ProctrackType=proctrack/linuxproc".into(),
        "TaskPlugin=task/none".into(),
        "SchedulerType=sched/builtin".into(),
        "SelectType=select/cons_tres".into(),
        "SelectTypeParameters=CR_CPU".into(),
        "MpiDefault=none".into(),
        "ReturnToService=2".into(),
        "JobAcctGatherType=jobacct_gather/none".into(),
        "AccountingStorageType=accounting_storage/none".into(),
        "JobCompType=jobcomp/none".into(),
        format!("NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN"),
        "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP".into(),
    ];
    std::fs::write(&conf, lines.join("\n") + "\n").unwrap_or_else(|e| panic!("{e}"));
    let c = conf.to_str().expect("a UTF-8 path");
    for (daemon, pid) in [("slurmctld", "slurmctld.pid"), ("slurmd", "slurmd.pid")] {
        daemons.pid_files.push(dir.join(pid));
        let o = sh(daemon, &["-f", c], dir, &[]);
        assert!(o.status.success(), "{daemon}: {}", text(&o));
    }
    // The node up and idle.
    let until = Instant::now() + Duration::from_secs(60);
    loop {
        let o = sh("sinfo", &["-h", "-o", "%t"], dir, &[("SLURM_CONF", c)]);
        if text(&o).trim() == "idle" {
            break;
        }
        assert!(
            Instant::now() < until,
            "the test cluster did not come up: {}\n{}",
            text(&o),
            std::fs::read_to_string(dir.join("slurmctld.log")).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    conf
}

/// The state of Slurm job `id` (`COMPLETED`, `PENDING`, …).
fn job_state(id: &str, dir: &Path, conf: &str) -> String {
    let o = sh(
        "scontrol",
        &["show", "job", id, "-o"],
        dir,
        &[("SLURM_CONF", conf)],
    );
    text(&o)
        .split_whitespace()
        .find_map(|f| f.strip_prefix("JobState="))
        .unwrap_or("UNKNOWN")
        .to_string()
}

/// Every log of the job folder, for a failure message.
fn logs(work: &Path) -> String {
    let dir = work.join("logs");
    files_in(&dir)
        .iter()
        .map(|n| {
            format!(
                "--- {n}\n{}",
                std::fs::read_to_string(dir.join(n)).unwrap_or_default()
            )
        })
        .collect()
}

#[test]
fn a_slurm_job_array_and_its_merge_write_the_single_run() {
    const WHAT: &str = "Slurm test";
    if !cfg!(target_os = "linux") {
        return skip(WHAT, "not Linux");
    }
    let uid = Command::new("id").arg("-u").output();
    if !uid.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0") {
        return skip(
            WHAT,
            "not root (the test starts its own slurmctld and slurmd)",
        );
    }
    let missing: Vec<&str> = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "scontrol",
        "sinfo",
    ]
    .into_iter()
    .filter(|c| !have(c))
    .collect();
    if !missing.is_empty() {
        return skip(
            WHAT,
            &format!(
                "{} not installed (Debian: apt-get install slurm-wlm munge)",
                missing.join(", ")
            ),
        );
    }
    let started = Instant::now();
    let dir = tempdir();
    let mut daemons = Daemons {
        pid_files: Vec::new(),
    };
    let conf = start_cluster(dir.path(), &mut daemons);
    let conf = conf.to_str().expect("a UTF-8 path").to_string();
    let up = started.elapsed().as_secs_f64();

    let work = dir.path().join("work");
    std::fs::create_dir_all(&work).unwrap_or_else(|e| panic!("{e}"));
    let project = save(&project(), &work, "study.ron");
    let path = path_with_program();
    let env = [("SLURM_CONF", conf.as_str()), ("PATH", path.as_str())];
    let submit = script("slurm-submit.sh");
    let o = sh(
        "sh",
        &[
            submit.to_str().expect("a UTF-8 path"),
            "study.ron",
            "3",
            "merged",
        ],
        &work,
        &env,
    );
    assert!(o.status.success(), "slurm-submit.sh: {}", text(&o));
    let merge_job = String::from_utf8_lossy(&o.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    assert!(
        merge_job.parse::<u64>().is_ok(),
        "slurm-submit.sh printed {merge_job:?}, not a job id"
    );
    let until = Instant::now() + Duration::from_secs(300);
    loop {
        let state = job_state(&merge_job, &work, &conf);
        if state == "COMPLETED" {
            break;
        }
        assert!(
            matches!(
                state.as_str(),
                "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING"
            ) && Instant::now() < until,
            "the merge job {merge_job} is {state}:\n{}",
            logs(&work)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let ran = started.elapsed().as_secs_f64() - up;
    // Three array tasks ran, each its part.
    let names = files_in(&work.join("logs"));
    for k in 1..=3 {
        assert!(names.contains(&format!("part-{k}.log")), "{names:?}");
        assert!(
            work.join("parts")
                .join(k.to_string())
                .join("shard.ron")
                .is_file(),
            "part {k}:\n{}",
            logs(&work)
        );
    }
    let merge_log = std::fs::read_to_string(work.join("logs/merge.log")).unwrap_or_default();
    assert!(merge_log.contains("wrote"), "{merge_log}");
    let single = single_run(&project, dir.path());
    assert_same_run(&single, &work.join("merged"), "the Slurm job array merged");
    assert!(files_in(&single).contains("study.csv"));
    drop(daemons);
    eprintln!(
        "{WHAT}: cluster up in {up:.1} s, 3 parts and the merge in {ran:.1} s, \
         the merged folder the single run's byte for byte"
    );
}

#[test]
fn gnu_parallel_runs_the_parts_resumes_a_failed_one_and_merges() {
    const WHAT: &str = "GNU parallel test";
    if !have("parallel") {
        return skip(
            WHAT,
            "parallel not installed (Debian: apt-get install parallel)",
        );
    }
    let dir = tempdir();
    let work = dir.path().join("work");
    std::fs::create_dir_all(work.join("parts")).unwrap_or_else(|e| panic!("{e}"));
    let project = save(&project(), &work, "study.ron");
    let path = path_with_program();
    let env = [("PATH", path.as_str())];
    let run = script("parallel-run.sh");
    let run = run.to_str().expect("a UTF-8 path");
    // Part 2 cannot write its folder: a file is in the way.
    let obstacle = work.join("parts").join("2");
    std::fs::write(&obstacle, "not a folder").unwrap_or_else(|e| panic!("{e}"));
    let o = sh("sh", &[run, "study.ron", "3", "merged"], &work, &env);
    assert!(!o.status.success(), "a part failed, yet: {}", text(&o));
    assert!(!work.join("merged").exists(), "merged after a failed part");
    let log = |w: &Path| std::fs::read_to_string(w.join("parts.log")).unwrap_or_default();
    let first = log(&work);
    // The header and the three parts; one of them failed with exit status 2.
    assert_eq!(first.lines().count(), 4, "{first}");
    let failed: Vec<&str> = first
        .lines()
        .skip(1)
        .filter(|l| l.split('\t').nth(6) != Some("0"))
        .collect();
    assert_eq!(failed.len(), 1, "{first}");
    assert!(failed[0].contains("--shard 2/3"), "{first}");

    std::fs::remove_file(&obstacle).unwrap_or_else(|e| panic!("{e}"));
    let o = sh("sh", &[run, "study.ron", "3", "merged"], &work, &env);
    assert!(o.status.success(), "{}", text(&o));
    let second = log(&work);
    let again: Vec<&str> = second.lines().skip(first.lines().count()).collect();
    assert_eq!(again.len(), 1, "only the failed part runs again:\n{second}");
    assert!(
        again[0].contains("--shard 2/3") && again[0].split('\t').nth(6) == Some("0"),
        "{second}"
    );
    let single = single_run(&project, dir.path());
    assert_same_run(&single, &work.join("merged"), "GNU parallel's parts merged");
    eprintln!(
        "{WHAT}: 3 parts (one failed, then resumed alone) and the merge, the merged folder \
         the single run's byte for byte"
    );
}
