//! Parameter studies: one numeric parameter of a variant or of its vehicle (or two, for a
//! map) swept over a list or a linear or logarithmic range. Every value is a variant of its
//! own — the base variant with that parameter changed — run through the same pipeline and
//! cache as any other variant, so a study point and a separate variant with the same values
//! share their results.

use serde::{Deserialize, Serialize};

use super::fields::{Field, FieldPath, num};
use super::{Damper, Project, Variant, Vehicle};

/// Most values along one axis.
pub const MAX_AXIS_POINTS: usize = 1000;
/// Most points of one study (the product of its axes' lengths): a 50 × 50 map.
pub(crate) const MAX_STUDY_POINTS: usize = 2500;
/// Most points of every study of a project together.
pub(crate) const MAX_TOTAL_STUDY_POINTS: usize = 5000;
/// Most studies in a project.
pub(crate) const MAX_STUDIES: usize = 50;

/// A parameter study of a project (`Project::studies`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Shown in the window and written in `study.csv`.
    pub name: String,
    /// The variant whose parameter is varied (its vehicle for a vehicle parameter).
    pub variant: String,
    /// One axis (index-versus-parameter curves and a family on the trade-off plane) or two
    /// (a map of an index).
    pub axes: Vec<StudyAxis>,
    /// Also run every point's random-road test (the time indexes `Jc`, `Jrh`), not only
    /// Algorithm 1 (the frequency indexes `J̃c`, `J̃rh`).
    #[serde(default)]
    pub time_indexes: bool,
    /// Weight `w` of comfort in the score `w·J̃c + (1 − w)·J̃rh` whose lowest point is the
    /// study's best, in [0, 1].
    #[serde(default = "half")]
    pub comfort_weight: f64,
}

fn half() -> f64 {
    0.5
}

/// One swept parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyAxis {
    /// The parameter's path from the variant: `damper.c_max`, `damper.law.alpha`, or
    /// `vehicle.m_wheel_kg` for one of its vehicle's.
    pub parameter: String,
    pub values: StudyValues,
}

/// The values of an axis (SI units, like the field itself).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum StudyValues {
    /// These values, in this order.
    List(Vec<f64>),
    /// `points` values evenly spaced from `from` to `to`, both included.
    Linear { from: f64, to: f64, points: usize },
    /// `points` log-spaced values from `from` to `to`, both included (both > 0).
    Log { from: f64, to: f64, points: usize },
}

impl StudyValues {
    /// How many values the axis has (without building them).
    pub fn len(&self) -> usize {
        match self {
            StudyValues::List(v) => v.len(),
            StudyValues::Linear { points, .. } | StudyValues::Log { points, .. } => *points,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values (at most [`MAX_AXIS_POINTS`]; the validation refuses more).
    pub fn values(&self) -> Vec<f64> {
        match *self {
            StudyValues::List(ref v) => v.iter().take(MAX_AXIS_POINTS).copied().collect(),
            StudyValues::Linear { from, to, points } => {
                let n = points.min(MAX_AXIS_POINTS);
                (0..n)
                    .map(|i| match (i, n) {
                        (_, 1) => from,
                        (i, n) if i == n - 1 => to,
                        (i, n) => {
                            snap((from * (n - 1 - i) as f64 + to * i as f64) / (n - 1) as f64)
                        }
                    })
                    .collect()
            }
            StudyValues::Log { from, to, points } => {
                log_grid(from, to, points.min(MAX_AXIS_POINTS))
                    .into_iter()
                    .map(snap)
                    .collect()
            }
        }
    }

    /// Whether the values are log-spaced (a log axis draws them evenly).
    pub(crate) fn is_log(&self) -> bool {
        matches!(self, StudyValues::Log { .. })
    }
}

/// `x` as the short decimal it stands for when it is one within rounding
/// (0.30000000000000004 → 0.3, 9999.999999999998 → 10000): a value within 1e-12 relative
/// of a decimal of at most nine significant digits becomes that decimal, any other is kept
/// as computed. So a range's values equal the values typed for separate variants (and share
/// their results), while a log range's irrational values stay the grid's exactly.
pub(crate) fn snap(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let text = format!("{x:.11e}");
    let Ok(rounded) = text.parse::<f64>() else {
        return x;
    };
    let mantissa = text.split_once('e').map_or(text.as_str(), |(m, _)| m);
    let digits = mantissa
        .trim_start_matches('-')
        .replace('.', "")
        .trim_end_matches('0')
        .len();
    if digits <= 9 { rounded } else { x }
}

/// `n` log-spaced values from `lo` to `hi` inclusive.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => {
            let r = (hi / lo).ln() / (n - 1) as f64;
            (0..n)
                .map(|i| {
                    if i == n - 1 {
                        hi
                    } else {
                        lo * (r * i as f64).exp()
                    }
                })
                .collect()
        }
    }
}

/// A parameter a study can sweep: a numeric field of the variant or of its vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parameter {
    pub field: Field,
    /// A field of the variant's vehicle (`vehicle.…`), not of the variant.
    pub of_vehicle: bool,
    /// A field of a half-car variant's rear damper (`rear_damper.…`).
    pub rear: bool,
    /// The project's driving speed (`settings.speed_m_s`), which a half car's rear wheel
    /// delay depends on: each point runs with its own speed.
    pub of_settings: bool,
}

impl Parameter {
    /// The parameter a path names (`damper.law.alpha`, `vehicle.m_body_kg`).
    pub fn parse(path: &str) -> Option<Parameter> {
        if path == SPEED_PATH {
            return Some(Parameter::SPEED);
        }
        let (of_vehicle, probe) = match path.strip_prefix("vehicle.") {
            Some(rest) => (true, format!("vehicles[0].{rest}")),
            None => (false, format!("variants[0].{path}")),
        };
        let p = FieldPath::parse(&probe)?;
        Some(Parameter {
            field: p.field,
            of_vehicle,
            rear: matches!(p.owner, super::fields::Owner::RearDamper(_)),
            of_settings: false,
        })
    }

    /// The driving speed of the time-defined roads (a half car's wheelbase delay).
    pub const SPEED: Parameter = Parameter {
        field: Field::SpeedMS,
        of_vehicle: false,
        rear: false,
        of_settings: true,
    };

    /// The path as a study names it.
    pub fn path(self) -> String {
        if self.of_settings {
            SPEED_PATH.to_string()
        } else if self.of_vehicle {
            format!("vehicle.{}", self.field.suffix())
        } else if self.rear {
            format!("rear_{}", self.field.suffix())
        } else {
            self.field.suffix().to_string()
        }
    }

    /// The field in a project whose variant 0 and vehicle 0 are the study's.
    fn in_probe(self) -> FieldPath {
        use super::fields::Owner;
        FieldPath::of(
            if self.of_settings {
                Owner::Settings
            } else if self.of_vehicle {
                Owner::Vehicle(0)
            } else if self.rear {
                Owner::RearDamper(0)
            } else {
                Owner::Variant(0)
            },
            self.field,
        )
    }

    /// "Sprung mass M" or "c_max", for axis labels.
    pub fn label(self) -> &'static str {
        self.field.spec().label
    }

    /// Every parameter a study of `variant` can sweep: its damper's and law's fields that
    /// it has, then its vehicle's (an optional field that is unset, such as an end-stop
    /// or a controller rate, can be swept: the study sets it).
    /// A half car's rear damper's fields and its vehicle's half-car fields count only when
    /// the variant has them (on `vehicle`, when known).
    pub fn all_for(variant: &Variant, vehicle: Option<&super::Vehicle>) -> Vec<Parameter> {
        use super::fields::Owner;
        let probe = Project {
            version: super::FORMAT_VERSION,
            name: String::new(),
            description: String::new(),
            vehicles: vec![vehicle.cloned().unwrap_or_else(dummy_vehicle)],
            variants: vec![variant.clone()],
            settings: Default::default(),
            studies: Vec::new(),
        };
        let mut out = Vec::new();
        for (owner, of_vehicle, rear) in [
            (Owner::Variant(0), false, false),
            (Owner::RearDamper(0), false, true),
            (Owner::Vehicle(0), true, false),
        ] {
            for path in FieldPath::all_of(owner) {
                // A field the probe has (an unset optional one included: setting it on).
                if path.set(&mut probe.clone(), 1.0) {
                    out.push(Parameter {
                        field: path.field,
                        of_vehicle,
                        rear,
                        of_settings: false,
                    });
                }
            }
        }
        // The driving speed matters only to a half car (its rear wheel's delay).
        if probe.vehicles[0].half().is_some() && vehicle.is_some() {
            out.push(Parameter::SPEED);
        }
        out
    }
}

impl Parameter {
    /// The parameter's value in `variant` of `project` (or its vehicle); `None` for an
    /// unset optional field.
    pub fn current(self, project: &Project, variant: &Variant) -> Option<f64> {
        if self.of_settings {
            FieldPath::settings(self.field).get(project)
        } else if self.of_vehicle {
            let i = project
                .vehicles
                .iter()
                .position(|v| v.name == variant.vehicle)?;
            FieldPath::vehicle(i, self.field).get(project)
        } else {
            let i = project
                .variants
                .iter()
                .position(|v| v.name == variant.name)?;
            let owner = if self.rear {
                super::fields::Owner::RearDamper(i)
            } else {
                super::fields::Owner::Variant(i)
            };
            FieldPath::of(owner, self.field).get(project)
        }
    }

    /// Values a new axis of this parameter starts with: its current value halved, kept
    /// and doubled (a blend in [0, 1] from 0 to 1), on a log range for positive values.
    pub fn starting_values(self, project: &Project, variant: &Variant) -> StudyValues {
        if matches!(self.field, Field::Alpha | Field::Beta) {
            return StudyValues::Linear {
                from: 0.0,
                to: 1.0,
                points: 6,
            };
        }
        match self.current(project, variant) {
            Some(v) if v > 0.0 => StudyValues::Log {
                from: v / 2.0,
                to: v * 2.0,
                points: 5,
            },
            Some(v) => StudyValues::List(vec![v]),
            None => StudyValues::List(vec![self.field.spec().range.lo.max(0.0)]),
        }
    }
}

fn dummy_vehicle() -> Vehicle {
    super::Preset::Car.vehicle()
}

/// The path a study names the driving speed by.
pub const SPEED_PATH: &str = "settings.speed_m_s";

/// One value of a study: the base variant with the study's parameters set, on its vehicle
/// (a copy with the parameter set, for a vehicle parameter), at its driving speed.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPoint {
    /// The value of each axis.
    pub values: Vec<f64>,
    /// Position along each axis.
    pub at: Vec<usize>,
    pub variant: Variant,
    pub vehicle: Vehicle,
    /// The point's driving speed, when a study sweeps it (else the project's).
    pub speed_m_s: Option<f64>,
}

impl StudyPoint {
    /// The settings the point runs with: the project's, at the point's driving speed.
    pub fn settings(
        &self,
        project: &std::sync::Arc<super::Settings>,
    ) -> std::sync::Arc<super::Settings> {
        match self.speed_m_s {
            Some(v) if v != project.speed_m_s => std::sync::Arc::new(super::Settings {
                speed_m_s: v,
                ..(**project).clone()
            }),
            _ => project.clone(),
        }
    }
}

impl Study {
    /// The parsed parameters of the axes (`None` for a path that names none).
    pub fn parameters(&self) -> Vec<Option<Parameter>> {
        self.axes
            .iter()
            .map(|a| Parameter::parse(&a.parameter))
            .collect()
    }

    /// The number of points (the product of the axes' lengths, saturating).
    pub fn len(&self) -> usize {
        self.axes
            .iter()
            .fold(1usize, |n, a| n.saturating_mul(a.values.len()))
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The points, the last axis varying fastest. Fails, naming the axis, when a parameter
    /// names no field the variant has, or when the variant or its vehicle is missing.
    pub fn points(&self, project: &Project) -> Result<Vec<StudyPoint>, String> {
        let base = project
            .variant(&self.variant)
            .ok_or_else(|| format!("the variant '{}' is not in the project", self.variant))?;
        let vehicle = project.vehicle(&base.vehicle).ok_or_else(|| {
            format!(
                "the variant '{}' uses the vehicle '{}', which is not in the project",
                base.name, base.vehicle
            )
        })?;
        if self.axes.is_empty() || self.axes.len() > 2 {
            return Err(format!(
                "a study has one or two axes, got {}",
                self.axes.len()
            ));
        }
        if self.len() > MAX_STUDY_POINTS {
            return Err(format!(
                "a study has at most {MAX_STUDY_POINTS} points, got {}",
                self.len()
            ));
        }
        let mut axes = Vec::new();
        for (a, axis) in self.axes.iter().enumerate() {
            let p = Parameter::parse(&axis.parameter).ok_or_else(|| {
                format!(
                    "axes[{a}].parameter: '{}' is not a parameter of a variant, its vehicle \
                     or the driving speed ({SPEED_PATH})",
                    axis.parameter
                )
            })?;
            if p.of_settings && vehicle.half().is_none() {
                return Err(format!(
                    "axes[{a}].parameter: the driving speed sets a half car's rear wheel \
                     delay; the vehicle '{}' of the variant '{}' is a quarter car",
                    vehicle.name, base.name
                ));
            }
            axes.push((p, axis.values.values()));
        }
        if axes.iter().any(|a| a.1.is_empty()) {
            return Ok(Vec::new());
        }
        let mut points = Vec::with_capacity(self.len());
        let mut at = vec![0usize; axes.len()];
        'outer: loop {
            let values: Vec<f64> = at.iter().zip(&axes).map(|(&i, a)| a.1[i]).collect();
            let mut probe = Project {
                version: project.version,
                name: String::new(),
                description: String::new(),
                vehicles: vec![vehicle.clone()],
                variants: vec![base.clone()],
                settings: super::Settings {
                    speed_m_s: project.settings.speed_m_s,
                    ..Default::default()
                },
                studies: Vec::new(),
            };
            for (a, (p, _)) in axes.iter().enumerate() {
                if !p.in_probe().set(&mut probe, values[a]) {
                    return Err(format!(
                        "axes[{a}].parameter: the variant '{}' ({}) has no '{}'",
                        base.name,
                        damper_kind(&base.damper),
                        self.axes[a].parameter
                    ));
                }
            }
            let (Some(vehicle), Some(mut variant)) = (probe.vehicles.pop(), probe.variants.pop())
            else {
                return Err("internal: the study's probe lost its variant".into());
            };
            variant.name = point_name(&self.name, &axes, &values);
            let speed_m_s = axes
                .iter()
                .any(|(p, _)| p.of_settings)
                .then_some(probe.settings.speed_m_s);
            points.push(StudyPoint {
                values,
                at: at.clone(),
                variant,
                vehicle,
                speed_m_s,
            });
            // Advance the last axis fastest.
            for a in (0..at.len()).rev() {
                at[a] += 1;
                if at[a] < axes[a].1.len() {
                    continue 'outer;
                }
                at[a] = 0;
            }
            break;
        }
        Ok(points)
    }

    /// The study for `variant`'s own trade-off: the parameter that moves its law between
    /// comfort and road holding, over the range a tuning engineer would try first. `None`
    /// for a passive variant (its family is the passive trade-off curve itself).
    pub fn family_of(variant: &Variant) -> Option<Study> {
        use super::ControlLaw as L;
        let Damper::SemiActive {
            c_min, c_max, law, ..
        } = &variant.damper
        else {
            return None;
        };
        let axis = |field: Field, values: StudyValues| StudyAxis {
            parameter: field.suffix().into(),
            values,
        };
        let c_max_range = || {
            let lo = (c_min * 1.25).max(c_max / 4.0).max(1.0);
            let hi = (c_max * 4.0).max(lo * 2.0).min(1e6);
            axis(
                Field::CMax,
                StudyValues::Log {
                    from: lo,
                    to: hi,
                    points: 9,
                },
            )
        };
        let a = match law {
            L::SkyhookLa { .. } => axis(
                Field::Alpha,
                StudyValues::Linear {
                    from: 0.0,
                    to: 1.0,
                    points: 11,
                },
            ),
            L::Hybrid { .. } => axis(
                Field::Beta,
                StudyValues::Linear {
                    from: 0.0,
                    to: 1.0,
                    points: 11,
                },
            ),
            L::Lq { q_a, .. } => {
                let q = if *q_a > 0.0 { *q_a } else { 1.0 };
                axis(
                    Field::LqQa,
                    StudyValues::Log {
                        from: q / 100.0,
                        to: q * 100.0,
                        points: 9,
                    },
                )
            }
            _ => c_max_range(),
        };
        Some(Study {
            name: format!("{} family", variant.name),
            variant: variant.name.clone(),
            axes: vec![a],
            time_indexes: false,
            comfort_weight: 0.5,
        })
    }
}

fn damper_kind(d: &Damper) -> String {
    match d {
        Damper::Passive { .. } => "passive".into(),
        Damper::SemiActive { law, .. } => law.label().to_string(),
    }
}

/// "SH-LA α · alpha = 0.25": the study's name and the point's values.
fn point_name(study: &str, axes: &[(Parameter, Vec<f64>)], values: &[f64]) -> String {
    let parts: Vec<String> = axes
        .iter()
        .zip(values)
        .map(|((p, _), v)| {
            let spec = p.field.spec();
            format!(
                "{} = {} {}",
                spec.label,
                num(v * spec.scale),
                spec.shown_unit
            )
        })
        .collect();
    format!("{} · {}", study, parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_and_log_values_hit_both_ends() {
        let lin = StudyValues::Linear {
            from: 0.0,
            to: 1.0,
            points: 5,
        };
        assert_eq!(lin.values(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let log = StudyValues::Log {
            from: 10.0,
            to: 1000.0,
            points: 3,
        }
        .values();
        assert_eq!(log[0], 10.0);
        assert!((log[1] - 100.0).abs() < 1e-9);
        assert_eq!(log[2], 1000.0);
    }

    #[test]
    fn range_values_are_the_decimals_a_user_types() {
        let lin = StudyValues::Linear {
            from: 0.1,
            to: 0.5,
            points: 5,
        }
        .values();
        assert_eq!(lin, vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        let log = StudyValues::Log {
            from: 1000.0,
            to: 100_000.0,
            points: 3,
        }
        .values();
        assert_eq!(log, vec![1000.0, 10_000.0, 100_000.0]);
        // An irrational grid value is kept as computed.
        let g = log_grid(100.0, 10_000.0, 50);
        let v = StudyValues::Log {
            from: 100.0,
            to: 10_000.0,
            points: 50,
        }
        .values();
        assert_eq!(g, v);
        assert_eq!(snap(0.30000000000000004), 0.3);
        assert_eq!(snap(-9999.999999999998), -10_000.0);
        assert_eq!(snap(std::f64::consts::PI), std::f64::consts::PI);
    }

    #[test]
    fn parameters_parse_for_variants_and_vehicles() {
        let p = Parameter::parse("damper.law.alpha").expect("alpha");
        assert_eq!(p.field, Field::Alpha);
        assert!(!p.of_vehicle);
        let p = Parameter::parse("vehicle.m_wheel_kg").expect("wheel mass");
        assert_eq!(p.field, Field::MWheel);
        assert!(p.of_vehicle);
        assert_eq!(p.path(), "vehicle.m_wheel_kg");
        assert!(Parameter::parse("damper.nothing").is_none());
        assert!(Parameter::parse("m_wheel_kg").is_none());
    }
}
