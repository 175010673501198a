//! Measured road profiles (methods.md §10.5): a distance/elevation table (CSV) or an OpenCRG
//! file ([`crate::crg`]), read once per content, the track or long section a test drives
//! taken out, and resampled to the time step at the test's speed.
//!
//! A CSV table is parsed as it is read, an OpenCRG file read whole (either at most
//! [`MAX_PROFILE_FILE_BYTES`]), and what was read is cached by path, length and modification
//! time: a test planned again on an unchanged file reads nothing; an edited
//! file is read again, and its content hash (part of every result key of the test) changes,
//! so its results run again. Every refusal names the file and the line (or the byte offset
//! of a binary record).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use crate::crg::ReadError;
use crate::project::limits::{MAX_PROFILE_SPACING_M, MIN_PROFILE_SPACING_M};
use crate::project::{BaseDir, ProfileTrack, RoadProfile};

/// Largest profile file read, bytes.
pub const MAX_PROFILE_FILE_BYTES: u64 = 256 << 20;
/// Most samples of one profile (a CSV table's rows, an OpenCRG grid's cross sections).
pub const MAX_PROFILE_POINTS: usize = 20_000_000;
/// Most files whose content is kept read, and most values among them.
const MAX_CACHED_FILES: usize = 64;
const MAX_CACHED_VALUES: usize = 60_000_000;

/// Longest run of missing values (OpenCRG `*` fields, NaN) filled by linear
/// interpolation along the road; a longer run is refused.
pub const MAX_MISSING_RUN: usize = 5;

/// A longitudinal profile: elevations `z` at strictly increasing distances `x`.
#[derive(Debug)]
pub struct Profile {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// Missing values filled by interpolation.
    pub filled: usize,
    /// Missing values at the ends of the profile, left out of it.
    pub trimmed: usize,
    /// Elevation columns the file has (a CSV table's 1 or 2; an OpenCRG file's 1: its long
    /// section).
    pub tracks: usize,
    /// What was read: "CSV, track z_m", "OpenCRG KRBI, long section at v = 0 m".
    pub what: String,
    /// The content hash of the file (FNV-1a of its bytes).
    pub hash: u64,
}

impl Profile {
    /// Length from the first sample to the last, m.
    pub fn length_m(&self) -> f64 {
        match (self.x.first(), self.x.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The largest spacing between two samples, m.
    pub fn max_spacing_m(&self) -> f64 {
        self.x.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
    }
}

/// A CSV table's elevation columns: each one's name and values.
pub(crate) type Tracks = Vec<(String, Vec<f64>)>;

/// What a profile file holds, parsed.
#[derive(Debug)]
pub(crate) enum Table {
    /// A CSV table: the distances and each elevation column by name.
    Csv {
        x: Vec<f64>,
        tracks: Vec<(String, Vec<f64>)>,
    },
    /// An OpenCRG grid.
    Crg(crate::crg::Grid),
}

struct Cached {
    len: u64,
    modified: Option<SystemTime>,
    /// Whether the file was last modified well before it was read (a later edit then
    /// changes its modification time even where the file system keeps whole seconds);
    /// otherwise it is read again next time.
    settled: bool,
    hash: u64,
    table: Arc<Result<Table, ReadError>>,
}

static CACHE: Mutex<Option<HashMap<PathBuf, Cached>>> = Mutex::new(None);

/// Whether `file` is read as OpenCRG (its extension `.crg`) rather than CSV.
pub fn is_crg(file: &str) -> bool {
    Path::new(file)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("crg"))
}

/// The parsed content of `path` and its content hash, from the cache when the file's
/// length and modification time are those it was read at.
fn table_of(
    path: &Path,
    crg: bool,
    relaxed: bool,
) -> Result<(u64, Arc<Result<Table, ReadError>>), String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("{shown}: is not a file"));
    }
    if meta.len() > MAX_PROFILE_FILE_BYTES {
        return Err(format!(
            "{shown}: {} MiB, larger than the {} MiB a profile file may be",
            meta.len() >> 20,
            MAX_PROFILE_FILE_BYTES >> 20
        ));
    }
    let modified = meta.modified().ok();
    {
        let cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(c) = cache.as_ref().and_then(|m| m.get(path))
            && (c.settled || relaxed)
            && c.len == meta.len()
            && c.modified == modified
        {
            return Ok((c.hash, c.table.clone()));
        }
    }
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("{shown}: {e}"))?;
    let too_large = || {
        format!(
            "{shown}: larger than the {} MiB a profile file may be",
            MAX_PROFILE_FILE_BYTES >> 20
        )
    };
    let (hash, table) = if crg {
        // An OpenCRG file is read whole (within the size limit): its binary records are
        // addressed by offset.
        let mut bytes = Vec::new();
        file.take(MAX_PROFILE_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| format!("{shown}: {e}"))?;
        if bytes.len() as u64 > MAX_PROFILE_FILE_BYTES {
            return Err(too_large());
        }
        (
            crate::fsutil::fnv1a(&bytes),
            crate::crg::parse(&bytes).map(Table::Crg),
        )
    } else {
        // A CSV table is parsed as it is read, and hashed on the way.
        let mut reader = HashingReader {
            inner: std::io::BufReader::with_capacity(
                1 << 16,
                file.take(MAX_PROFILE_FILE_BYTES + 1),
            ),
            hash: crate::fsutil::Fnv1a::new(),
            read: 0,
        };
        let table = parse_csv(&mut reader).map(|(x, tracks)| Table::Csv { x, tracks });
        // What the parser left unread (after an error) still counts in the hash.
        std::io::copy(&mut reader, &mut std::io::sink()).map_err(|e| format!("{shown}: {e}"))?;
        if reader.read > MAX_PROFILE_FILE_BYTES {
            return Err(too_large());
        }
        (reader.hash.finish(), table)
    };
    let table = Arc::new(table);
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let map = cache.get_or_insert_with(HashMap::new);
    // At most a few files and MAX_CACHED_VALUES values at a time: forget others first.
    map.remove(path);
    let size = |t: &Arc<Result<Table, ReadError>>| match t.as_ref() {
        Ok(Table::Csv { x, tracks }) => x.len() * (1 + tracks.len()),
        Ok(Table::Crg(g)) => g.z.len(),
        Err(_) => 0,
    };
    let mut total: usize = map.values().map(|c| size(&c.table)).sum::<usize>() + size(&table);
    while (total > MAX_CACHED_VALUES || map.len() >= MAX_CACHED_FILES) && !map.is_empty() {
        let Some(k) = map.keys().next().cloned() else {
            break;
        };
        if let Some(c) = map.remove(&k) {
            total -= size(&c.table);
        }
    }
    map.insert(
        path.to_path_buf(),
        Cached {
            len: meta.len(),
            modified,
            settled: modified.is_some_and(|m| {
                SystemTime::now()
                    .duration_since(m)
                    .is_ok_and(|age| age.as_secs_f64() > 2.0)
            }),
            hash,
            table: table.clone(),
        },
    );
    Ok((hash, table))
}

/// A reader that hashes what it reads.
struct HashingReader<R> {
    inner: R,
    hash: crate::fsutil::Fnv1a,
    read: u64,
}

impl<R: std::io::Read> std::io::Read for HashingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hash.update(&buf[..n]);
        self.read += n as u64;
        Ok(n)
    }
}

/// The content hash of a test's profile file, for the result keys (an error message when it
/// cannot be read: the key then differs from any real one, and validation refuses it).
pub fn content_hash(spec: &RoadProfile, base: &BaseDir) -> Result<u64, String> {
    let path = base.resolve(&spec.file);
    table_of(&path, is_crg(&spec.file), false).map(|(h, _)| h)
}

/// The profile `spec` names, read (or taken from the cache) and its track or long section
/// taken out; errors name the file and the line.
pub fn load(spec: &RoadProfile, base: &BaseDir) -> Result<Arc<Profile>, String> {
    load_from(spec, base, false)
}

/// [`load`] for a display: a file modified in the last seconds is taken from the cache
/// when its length and modification time are those it was read at (the runs and the
/// validation read it again until its time is settled).
pub fn load_for_display(spec: &RoadProfile, base: &BaseDir) -> Result<Arc<Profile>, String> {
    load_from(spec, base, true)
}

type ProfileKey = (PathBuf, u64, ProfileTrack, u64);

static PROFILES: Mutex<Option<HashMap<ProfileKey, Arc<Profile>>>> = Mutex::new(None);

fn load_from(spec: &RoadProfile, base: &BaseDir, relaxed: bool) -> Result<Arc<Profile>, String> {
    if spec.file.trim().is_empty() {
        return Err("no file given".into());
    }
    let path = base.resolve(&spec.file);
    let (hash, table) = table_of(&path, is_crg(&spec.file), relaxed)?;
    let key = (path.clone(), hash, spec.track, spec.v_m.to_bits());
    if let Some(p) = PROFILES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
        .and_then(|m| m.get(&key))
    {
        return Ok(p.clone());
    }
    let shown = path.display();
    let table = match table.as_ref() {
        Ok(t) => t,
        Err(e) if e.at.is_empty() => return Err(format!("{shown}: {}", e.message)),
        Err(e) => return Err(format!("{shown}, {}: {}", e.at, e.message)),
    };
    let (x, z, what, tracks) = match table {
        Table::Csv { x, tracks } => {
            let (name, z) = match (tracks.len(), spec.track) {
                (1, _) => &tracks[0],
                (_, ProfileTrack::Left) => &tracks[0],
                (_, ProfileTrack::Right) => &tracks[1],
            };
            (
                x.clone(),
                z.clone(),
                format!("CSV, track {name}"),
                tracks.len(),
            )
        }
        Table::Crg(g) => {
            let (x, z) = g
                .long_section(spec.v_m)
                .map_err(|m| format!("{shown}: {m}"))?;
            (
                x,
                z,
                format!(
                    "OpenCRG {}, long section at v = {} m",
                    g.format,
                    crate::project::fields::num(spec.v_m)
                ),
                1,
            )
        }
    };
    let (x, z, filled, trimmed) = fill_missing(x, z).map_err(|m| format!("{shown}: {m}"))?;
    let profile = Arc::new(Profile {
        x,
        z,
        filled,
        trimmed,
        what,
        hash,
        tracks,
    });
    let mut cache = PROFILES.lock().unwrap_or_else(|e| e.into_inner());
    let map = cache.get_or_insert_with(HashMap::new);
    if map.len() >= 16 {
        map.clear();
    }
    map.insert(key, profile.clone());
    Ok(profile)
}

/// Missing values (NaN) at the ends of the profile left out of it, and those inside filled
/// by linear interpolation between their neighbours along the road, where a run is at most
/// [`MAX_MISSING_RUN`] long: the profile, the values filled and the values left out.
fn fill_missing(
    mut x: Vec<f64>,
    mut z: Vec<f64>,
) -> Result<(Vec<f64>, Vec<f64>, usize, usize), String> {
    let first = z.iter().position(|v| !v.is_nan()).unwrap_or(z.len());
    let last = z.iter().rposition(|v| !v.is_nan()).map_or(0, |k| k + 1);
    if last < first + 2 {
        return Err(format!(
            "{} value(s) of the profile are missing: fewer than two remain",
            z.iter().filter(|v| v.is_nan()).count()
        ));
    }
    let trimmed = first + (z.len() - last);
    x.truncate(last);
    z.truncate(last);
    x.drain(..first);
    z.drain(..first);
    let mut filled = 0;
    let mut k = 0;
    while k < z.len() {
        if !z[k].is_nan() {
            k += 1;
            continue;
        }
        let start = k;
        while k < z.len() && z[k].is_nan() {
            k += 1;
        }
        let run = k - start;
        if run > MAX_MISSING_RUN {
            return Err(format!(
                "{run} missing value(s) from x = {} m; at most {MAX_MISSING_RUN} in a row \
                 between two values are filled",
                crate::project::fields::num(x[start])
            ));
        }
        let (x0, z0, x1, z1) = (x[start - 1], z[start - 1], x[k], z[k]);
        for i in start..k {
            z[i] = z0 + (z1 - z0) * (x[i] - x0) / (x1 - x0);
        }
        filled += run;
    }
    Ok((x, z, filled, trimmed))
}

/// Parse a CSV profile: a header `x_m,z_m` or `x_m,z_left_m,z_right_m` (other names with
/// the same units are read by position: distance first, m, then one or two elevations,
/// m), then rows of finite numbers with `x` strictly increasing, spaced between
/// [`MIN_PROFILE_SPACING_M`] and [`MAX_PROFILE_SPACING_M`]. Lines starting with `#` are
/// comments.
pub(crate) fn parse_csv(bytes: impl std::io::Read) -> Result<(Vec<f64>, Tracks), ReadError> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(bytes);
    let mut records = r.records();
    let header = match records.next() {
        None => return Err(ReadError::whole("empty: no header row (x_m,z_m)")),
        Some(Err(e)) => return Err(csv_error(&e)),
        Some(Ok(h)) => h,
    };
    let line_of = |rec: &csv::StringRecord| rec.position().map_or(0, |p| p.line() as usize);
    let names: Vec<String> = header.iter().map(str::to_string).collect();
    let hline = line_of(&header);
    if !(2..=3).contains(&names.len()) {
        return Err(ReadError::at_line(
            hline,
            format!(
                "the header has {} column(s); a profile has x_m,z_m or x_m,z_left_m,z_right_m",
                names.len()
            ),
        ));
    }
    if names.iter().any(|n| n.parse::<f64>().is_ok()) {
        return Err(ReadError::at_line(
            hline,
            "the first row holds numbers: a header row (x_m,z_m) must come first",
        ));
    }
    if !names[0].ends_with("_m") || names[1..].iter().any(|n| !n.ends_with("_m")) {
        return Err(ReadError::at_line(
            hline,
            format!(
                "the columns are {}: each must be in metres (a name ending in _m, e.g. \
                 x_m,z_m)",
                names.join(",")
            ),
        ));
    }
    let mut x = Vec::new();
    let mut tracks: Vec<Vec<f64>> = vec![Vec::new(); names.len() - 1];
    for rec in records {
        let rec = rec.map_err(|e| csv_error(&e))?;
        let line = line_of(&rec);
        if rec.len() == 1 && rec[0].is_empty() {
            continue;
        }
        if rec.len() != names.len() {
            return Err(ReadError::at_line(
                line,
                format!("{} value(s), the header has {}", rec.len(), names.len()),
            ));
        }
        if x.len() >= MAX_PROFILE_POINTS {
            return Err(ReadError::at_line(
                line,
                format!("more than {MAX_PROFILE_POINTS} rows, the most a profile may have"),
            ));
        }
        let mut values = [0.0; 3];
        for (i, cell) in rec.iter().enumerate() {
            let v: f64 = cell.parse().map_err(|_| {
                ReadError::at_line(line, format!("{} = {cell:?} is not a number", names[i]))
            })?;
            if !v.is_finite() {
                return Err(ReadError::at_line(
                    line,
                    format!("{} = {cell} is not a finite number", names[i]),
                ));
            }
            values[i] = v;
        }
        if let Some(&prev) = x.last() {
            check_spacing(prev, values[0], &names[0]).map_err(|m| ReadError::at_line(line, m))?;
        }
        x.push(values[0]);
        for (t, v) in tracks.iter_mut().zip(&values[1..]) {
            t.push(*v);
        }
    }
    if x.len() < 2 {
        return Err(ReadError::whole(format!(
            "{} row(s) of values; a profile needs at least two",
            x.len()
        )));
    }
    Ok((x, names[1..].iter().cloned().zip(tracks).collect()))
}

/// That a sample at `x` may follow one at `prev`.
pub(crate) fn check_spacing(prev: f64, x: f64, name: &str) -> Result<(), String> {
    let d = x - prev;
    if d.is_nan() || d < MIN_PROFILE_SPACING_M {
        return Err(format!(
            "{name} = {} is not above the previous {} by at least {MIN_PROFILE_SPACING_M} m \
             ({name} must increase)",
            crate::project::fields::num(x),
            crate::project::fields::num(prev)
        ));
    }
    if d > MAX_PROFILE_SPACING_M {
        return Err(format!(
            "{name} = {} is {} m after the previous sample; samples must be at most \
             {MAX_PROFILE_SPACING_M} m apart",
            crate::project::fields::num(x),
            crate::project::fields::num(d)
        ));
    }
    Ok(())
}

fn csv_error(e: &csv::Error) -> ReadError {
    match e.position() {
        Some(p) => ReadError::at_line(p.line() as usize, e.to_string()),
        None => ReadError::whole(e.to_string()),
    }
}

/// How far along the profile a test drives, m: from its first sample plus `start_m` for
/// `speed·duration`.
pub fn driven_span(p: &Profile, spec: &RoadProfile, speed: f64, duration: f64) -> (f64, f64) {
    let from = p.x.first().copied().unwrap_or(0.0) + spec.start_m;
    (from, from + speed * duration)
}

/// That a drive of `steps` steps of `dt` at `speed` from `spec.start_m` stays on the
/// profile (what [`drive`] needs, and what the validation checks with the same numbers).
pub fn drive_fits(
    p: &Profile,
    spec: &RoadProfile,
    speed: f64,
    steps: usize,
    dt: f64,
) -> Result<(), String> {
    let duration = steps as f64 * dt;
    let (_, to) = driven_span(p, spec, speed, duration);
    let last = p.x.last().copied().unwrap_or(0.0);
    if to > last + 1e-9 * last.abs().max(1.0) {
        return Err(format!(
            "the drive reaches x = {} m and the profile ends at {} m: {} m/s for {} s from \
             start_m = {} needs {} m of profile",
            crate::project::fields::num(to),
            crate::project::fields::num(last),
            crate::project::fields::num(speed),
            crate::project::fields::num(duration),
            crate::project::fields::num(spec.start_m),
            crate::project::fields::num(speed * duration + spec.start_m)
        ));
    }
    Ok(())
}

/// The road under the wheel at `t = k·dt`, `k = 0 … steps`: the profile at
/// `x0 + start + v·t`, linearly interpolated, then detrended (the least-squares line
/// removed) and high-passed (zero phase) as `spec` asks. `Err` when the profile is shorter
/// than the drive.
pub fn drive(
    p: &Profile,
    spec: &RoadProfile,
    speed: f64,
    steps: usize,
    dt: f64,
) -> Result<Vec<f64>, String> {
    drive_fits(p, spec, speed, steps, dt)?;
    let duration = steps as f64 * dt;
    let (from, _) = driven_span(p, spec, speed, duration);
    let last = p.x.last().copied().unwrap_or(0.0);
    let mut out = Vec::with_capacity(steps + 1);
    let mut i = 0;
    for k in 0..=steps {
        let x = (from + speed * k as f64 * dt).min(last);
        while i + 2 < p.x.len() && p.x[i + 1] <= x {
            i += 1;
        }
        let (x0, x1) = (p.x[i], p.x[i + 1]);
        let f = (x - x0) / (x1 - x0);
        // On a sample, its value exactly.
        out.push(if f <= 0.0 {
            p.z[i]
        } else if f >= 1.0 {
            p.z[i + 1]
        } else {
            p.z[i] + f * (p.z[i + 1] - p.z[i])
        });
    }
    if spec.detrend {
        detrend(&mut out);
    }
    if let Some(lambda) = spec.high_pass_m {
        high_pass(&mut out, speed / lambda, dt);
    }
    Ok(out)
}

/// Remove the least-squares line.
fn detrend(z: &mut [f64]) {
    let n = z.len() as f64;
    if n < 2.0 {
        return;
    }
    let mean_k = (n - 1.0) / 2.0;
    let mean_z = z.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, v) in z.iter().enumerate() {
        let d = k as f64 - mean_k;
        sxy += d * (v - mean_z);
        sxx += d * d;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    for (k, v) in z.iter_mut().enumerate() {
        *v -= mean_z + slope * (k as f64 - mean_k);
    }
}

/// A first-order high-pass at `fc` Hz run forward and then backward (zero phase, −6 dB at
/// `fc`), each pass started from its first sample (no step at the start).
fn high_pass(z: &mut [f64], fc: f64, dt: f64) {
    if z.len() < 2 || fc.is_nan() || fc <= 0.0 {
        return;
    }
    let rc = 1.0 / (std::f64::consts::TAU * fc);
    let a = rc / (rc + dt);
    let pass = |z: &mut dyn Iterator<Item = &mut f64>| {
        let mut prev_x = None;
        let mut y = 0.0;
        for v in z {
            let x = *v;
            y = match prev_x {
                None => 0.0,
                Some(px) => a * (y + x - px),
            };
            prev_x = Some(x);
            *v = y;
        }
    };
    pass(&mut z.iter_mut());
    pass(&mut z.iter_mut().rev());
}

/// An ISO 8608 class fitted to a road's displacement spectrum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClassFit {
    /// `Gd(n0)` at `n0 = 0.1` cycles/m, m³.
    pub gd_n0_m3: f64,
    /// Waviness `w` of `Gd(n) = Gd(n0)·(n/n0)^(−w)`.
    pub waviness: f64,
    /// The class `Gd(n0)` falls in (A–H).
    pub class: char,
    /// The band fitted, cycles/m.
    pub n_from: f64,
    pub n_to: f64,
}

/// Fit `Gd(n) = Gd(n0)·(n/n0)^(−w)` to a road's temporal PSD `G(f)` (m²/Hz at `f_hz`)
/// driven at `speed` m/s — `n = f/v`, `Gd(n) = v·G(f)` — by least squares in log–log over
/// the bins with `n` in `[n_from, n_to]` (each bin weighted by `1/n`, so every octave counts
/// alike), and the ISO 8608 class of `Gd(n0)` (class A below 32·10⁻⁶ m³, each next one
/// four times higher). `None` with fewer than three bins in the band.
pub fn fit_class(f_hz: &[f64], g: &[f64], speed: f64, n_from: f64, n_to: f64) -> Option<ClassFit> {
    let n0 = 0.1;
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut bins = 0;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for (&f, &gf) in f_hz.iter().zip(g) {
        let n = f / speed;
        let gd = gf * speed;
        if !(n >= n_from && n <= n_to && gd > 0.0 && gd.is_finite()) {
            continue;
        }
        let (x, y, w) = ((n / n0).ln(), gd.ln(), 1.0 / n);
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
        bins += 1;
        lo = lo.min(n);
        hi = hi.max(n);
    }
    if bins < 3 {
        return None;
    }
    let det = sw * sxx - sx * sx;
    if det.is_nan() || det <= 0.0 {
        return None;
    }
    let slope = (sw * sxy - sx * sy) / det;
    let intercept = (sy - slope * sx) / sw;
    let gd_n0 = intercept.exp();
    Some(ClassFit {
        gd_n0_m3: gd_n0,
        waviness: -slope,
        class: class_of(gd_n0),
        n_from: lo,
        n_to: hi,
    })
}

/// The ISO 8608 class whose range holds `Gd(n0)`: A below 32·10⁻⁶ m³, B below 128·10⁻⁶,
/// and so on by factors of four, H from 131 072·10⁻⁶ on.
pub fn class_of(gd_n0: f64) -> char {
    let mut upper = 32e-6;
    for c in ['A', 'B', 'C', 'D', 'E', 'F', 'G'] {
        if gd_n0 < upper {
            return c;
        }
        upper *= 4.0;
    }
    'H'
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_are_read_with_their_lines_in_every_refusal() {
        let (x, t) = parse_csv(&b"x_m,z_m\n0,0\n# a comment\n0.5,0.01\n1,0.02\n"[..]).unwrap();
        assert_eq!(x, [0.0, 0.5, 1.0]);
        assert_eq!(t[0].0, "z_m");
        assert_eq!(t[0].1, [0.0, 0.01, 0.02]);
        let (_, t) = parse_csv(&b"x_m,z_left_m,z_right_m\n0,1,2\n0.1,3,4\n"[..]).unwrap();
        assert_eq!((t[0].1[1], t[1].1[1]), (3.0, 4.0));
        for (text, at, needle) in [
            (&b""[..], "", "no header"),
            (b"0,0\n1,1\n", "line 1", "header row"),
            (b"x,z\n0,0\n1,1\n", "line 1", "in metres"),
            (b"x_m\n0\n", "line 1", "1 column"),
            (b"x_m,z_m\n0,0\n1\n", "line 3", "1 value(s)"),
            (b"x_m,z_m\n0,0\n0.5,abc\n", "line 3", "not a number"),
            (b"x_m,z_m\n0,0\n0.5,NaN\n", "line 3", "not a finite"),
            (b"x_m,z_m\n0,0\n0,1\n", "line 3", "must increase"),
            (b"x_m,z_m\n0,0\n-1,1\n", "line 3", "must increase"),
            (b"x_m,z_m\n0,0\n2,1\n", "line 3", "at most 1 m apart"),
            (b"x_m,z_m\n0,0\n", "", "at least two"),
        ] {
            let e = parse_csv(text).unwrap_err();
            assert_eq!(e.at, at, "{}", String::from_utf8_lossy(text));
            assert!(e.message.contains(needle), "{e:?}");
        }
    }

    #[test]
    fn short_gaps_are_filled_and_long_or_open_ones_refused() {
        let x: Vec<f64> = (0..10).map(|k| k as f64 * 0.1).collect();
        let mut z: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        z[3] = f64::NAN;
        z[4] = f64::NAN;
        let (_, f, n, t) = fill_missing(x.clone(), z.clone()).unwrap();
        assert_eq!((n, t), (2, 0));
        assert!((f[3] - 0.6).abs() < 1e-12 && (f[4] - 0.8).abs() < 1e-12);
        // At the ends: left out, the profile starting at the first value.
        z[0] = f64::NAN;
        z[9] = f64::NAN;
        let (xs, f, n, t) = fill_missing(x.clone(), z).unwrap();
        assert_eq!((n, t, xs.len()), (2, 2, 8));
        assert_eq!((xs[0], f[0]), (x[1], 0.2));
        let mut z = vec![1.0; 10];
        for v in &mut z[2..9] {
            *v = f64::NAN;
        }
        assert!(
            fill_missing(x.clone(), z)
                .unwrap_err()
                .contains("7 missing")
        );
        assert!(
            fill_missing(x, vec![f64::NAN; 10])
                .unwrap_err()
                .contains("fewer than two")
        );
    }

    #[test]
    fn the_drive_interpolates_the_profile_at_the_wheel() {
        let x: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let z: Vec<f64> = x.iter().map(|v| 0.01 * v).collect();
        let p = Profile {
            x,
            z,
            filled: 0,
            trimmed: 0,
            what: String::new(),
            hash: 0,
            tracks: 1,
        };
        let spec = RoadProfile {
            start_m: 1.0,
            detrend: false,
            ..RoadProfile::default()
        };
        // 2 m/s for 0.5 s from 1 m: x from 1 to 2 m, z = 0.01·x.
        let road = drive(&p, &spec, 2.0, 500, 1e-3).unwrap();
        assert_eq!(road.len(), 501);
        for (k, z) in road.iter().enumerate() {
            let want = 0.01 * (1.0 + 2.0 * k as f64 * 1e-3);
            assert!((z - want).abs() < 1e-12, "{k}: {z} {want}");
        }
        // Detrended, a straight line is nothing.
        let flat = drive(&p, &RoadProfile::default(), 2.0, 500, 1e-3).unwrap();
        assert!(flat.iter().all(|z| z.abs() < 1e-12));
        // Past its end.
        let e = drive(&p, &spec, 2.0, 5000, 1e-3).unwrap_err();
        assert!(e.contains("profile ends at 10 m"), "{e}");
    }

    #[test]
    fn the_class_fit_reads_a_power_law_back_and_classes_follow_the_standard() {
        // Gd(n) = 64e-6·(n/0.1)^−2 (the middle of class B) at 20 m/s.
        let v = 20.0;
        let f: Vec<f64> = (1..3000).map(|k| k as f64 * 0.01).collect();
        let g: Vec<f64> = f
            .iter()
            .map(|f| 64e-6 * (f / v / 0.1).powf(-2.0) / v)
            .collect();
        let fit = fit_class(&f, &g, v, 0.011, 2.83).unwrap();
        assert!((fit.gd_n0_m3 / 64e-6 - 1.0).abs() < 1e-9, "{fit:?}");
        assert!((fit.waviness - 2.0).abs() < 1e-9);
        assert_eq!(fit.class, 'B');
        for (gd, c) in [
            (1e-6, 'A'),
            (31.9e-6, 'A'),
            (32e-6, 'B'),
            (256e-6, 'C'),
            (1024e-6, 'D'),
            (4096e-6, 'E'),
            (16384e-6, 'F'),
            (65536e-6, 'G'),
            (262144e-6, 'H'),
        ] {
            assert_eq!(class_of(gd), c, "{gd}");
        }
    }

    #[test]
    fn a_high_pass_removes_long_waves_and_keeps_short_ones() {
        let dt = 1e-3;
        let n = 20_000;
        let wave = |f: f64| -> Vec<f64> {
            (0..n)
                .map(|k| (std::f64::consts::TAU * f * k as f64 * dt).sin())
                .collect()
        };
        let rms = |z: &[f64]| {
            (z[n / 4..3 * n / 4].iter().map(|v| v * v).sum::<f64>() / (n as f64 / 2.0)).sqrt()
        };
        let mut long = wave(0.05);
        high_pass(&mut long, 2.0, dt);
        assert!(
            rms(&long) < 0.05 * std::f64::consts::FRAC_1_SQRT_2,
            "{}",
            rms(&long)
        );
        // 25 times the cut-off: the two passes keep 98.6 % of it (the first-order filter's
        // gain at 50 Hz and a 1 kHz rate is 0.993 a pass).
        let mut short = wave(50.0);
        high_pass(&mut short, 2.0, dt);
        assert!((rms(&short) / std::f64::consts::FRAC_1_SQRT_2 - 1.0).abs() < 0.02);
    }
}
