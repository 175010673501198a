//! The half car (halfcar.md): one side of a car, its body in heave and pitch on a front and
//! a rear axle, the rear wheel on the front wheel's road `(a+b)/v` later.
//!
//! Axes follow ISO 8855: x forward, z up, pitch θ about y (pointing left), positive nose
//! down. A body point `s` ahead of the centre of gravity moves by `z − s·θ`; the front axle
//! sits at `s = a`, the rear at `s = −b`, the seat at `s = seat_x`. Every displacement is
//! measured from static equilibrium, so gravity appears only in the tire loads.
//!
//! State `x = [z, θ, zw_f, zw_r, ż, θ̇, żw_f, żw_r]`. At corner `i` (arm `s_i`) the
//! suspension deflection is `zdef_i = z − s_i·θ − zw_i` (extension positive, as the
//! quarter car's `z − zt`) and the tire deflection `zdeft_i = zw_i − zr_i`. With the spring
//! force `Fs_i(zdef_i)` (end-stops included), the damper force `Fd_i` (`c_i·żdef_i` for a
//! coefficient) and the tire force `Ft_i(zdeft_i)` (lift-off included):
//!
//! ```text
//! M·z̈     =  −(Fs_f + Fd_f) − (Fs_r + Fd_r)
//! I·θ̈     =  a·(Fs_f + Fd_f) − b·(Fs_r + Fd_r)
//! m_i·z̈w_i =  Fs_i + Fd_i + Ft_i
//! ```
//!
//! Each corner is also a quarter car of its own (the body's static share over the axle,
//! `M·b/(a+b)` in front and `M·a/(a+b)` at the rear, on the axle's wheel, spring and tire):
//! its [`Plant`] gives the spring and tire forces and the static tire load, and the control
//! laws resolve their parameters (SH-ADD's cross-over, PDD's stiffness) against it. When
//! `I = M·a·b` the two corners do not couple at all and each is exactly that quarter car.

pub mod lq;
pub mod model;

use nalgebra::{Complex, SMatrix, SVector};

use crate::model::Plant;
use crate::project::{Axle, HalfCar, Vehicle, VehicleKind};

/// Index of the front corner.
pub const FRONT: usize = 0;
/// Index of the rear corner.
pub const REAR: usize = 1;

pub type Mat8 = SMatrix<f64, 8, 8>;
pub type Vec8 = SVector<f64, 8>;

/// What a half-car response is measured on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HalfOutput {
    /// Heave displacement `z` of the centre of gravity, m.
    Heave,
    /// Vertical displacement of the body over a corner's axle `z − s_i·θ`, m.
    Body(usize),
    /// Heave acceleration `z̈`, m/s².
    HeaveAcc,
    /// Pitch acceleration `θ̈`, rad/s².
    PitchAcc,
    /// Vertical acceleration of the seat point `z̈ − seat_x·θ̈`, m/s².
    SeatAcc,
    /// Suspension deflection of a corner, m.
    Deflection(usize),
    /// Tire deflection of a corner, m.
    TireDeflection(usize),
    /// Dynamic tire load of a corner `−kt·zdeft` (linear model), N.
    TireLoad(usize),
}

impl HalfOutput {
    /// Every output, in the order the tables list them.
    pub const ALL: [HalfOutput; 12] = [
        HalfOutput::Heave,
        HalfOutput::Body(FRONT),
        HalfOutput::Body(REAR),
        HalfOutput::HeaveAcc,
        HalfOutput::PitchAcc,
        HalfOutput::SeatAcc,
        HalfOutput::Deflection(FRONT),
        HalfOutput::Deflection(REAR),
        HalfOutput::TireDeflection(FRONT),
        HalfOutput::TireDeflection(REAR),
        HalfOutput::TireLoad(FRONT),
        HalfOutput::TireLoad(REAR),
    ];

    /// Column name with its unit ("pitch_acc_rad_s2").
    pub fn id(self) -> &'static str {
        match self {
            HalfOutput::Heave => "heave_m",
            HalfOutput::Body(FRONT) => "body_front_m",
            HalfOutput::Body(_) => "body_rear_m",
            HalfOutput::HeaveAcc => "heave_acc_m_s2",
            HalfOutput::PitchAcc => "pitch_acc_rad_s2",
            HalfOutput::SeatAcc => "seat_acc_m_s2",
            HalfOutput::Deflection(FRONT) => "zdef_front_m",
            HalfOutput::Deflection(_) => "zdef_rear_m",
            HalfOutput::TireDeflection(FRONT) => "zdeft_front_m",
            HalfOutput::TireDeflection(_) => "zdeft_rear_m",
            HalfOutput::TireLoad(FRONT) => "tire_load_front_n",
            HalfOutput::TireLoad(_) => "tire_load_rear_n",
        }
    }
}

/// A half car prepared for the inner loop.
#[derive(Clone, Debug)]
pub struct HalfPlant {
    /// Sprung mass of the side `M`, kg.
    pub m_body: f64,
    /// Pitch inertia `I`, kg·m².
    pub inertia: f64,
    /// Centre of gravity to the front axle `a` and to the rear axle `b`, m.
    pub a: f64,
    pub b: f64,
    /// Seat position ahead of the centre of gravity, m.
    pub seat_x: f64,
    /// Where the comfort acceleration is measured.
    pub comfort_at: crate::project::ComfortPoint,
    /// The corner a run reports (`FRONT` or `REAR`).
    pub corner: usize,
    /// The two corners as quarter cars (spring, tire, stroke, static load).
    pub corners: [Plant; 2],
    /// `1/M`, `1/I` and each wheel's `1/m_i` (the inner loop multiplies).
    inv_m_body: f64,
    inv_inertia: f64,
    inv_m_wheel: [f64; 2],
}

/// A quarter car of one corner: `m_share` of the body over `axle`.
fn corner_vehicle(name: &str, m_share: f64, axle: &Axle) -> Vehicle {
    Vehicle {
        name: name.to_string(),
        description: String::new(),
        m_body_kg: m_share,
        m_wheel_kg: axle.m_wheel_kg,
        k_spring_n_per_m: axle.k_spring_n_per_m,
        k_tire_n_per_m: axle.k_tire_n_per_m,
        stroke_min_m: axle.stroke_min_m,
        stroke_max_m: axle.stroke_max_m,
        end_stop_n_per_m: axle.end_stop_n_per_m,
        tire_lift_off: axle.tire_lift_off,
        kind: VehicleKind::Quarter,
    }
}

impl HalfPlant {
    /// The half car of `v`; `None` for a quarter car.
    pub fn new(v: &Vehicle) -> Option<HalfPlant> {
        let h = v.half()?;
        Some(HalfPlant::of(v.m_body_kg, h, &v.front_axle()))
    }

    /// The half car of sprung mass `m_body` with `half`'s body and rear axle and `front`.
    pub fn of(m_body: f64, half: &HalfCar, front: &Axle) -> HalfPlant {
        let l = half.a_m + half.b_m;
        HalfPlant {
            m_body,
            inertia: half.pitch_inertia_kg_m2,
            a: half.a_m,
            b: half.b_m,
            seat_x: half.seat_x_m,
            comfort_at: half.comfort_at,
            corner: half.corner.index(),
            inv_m_body: 1.0 / m_body,
            inv_inertia: 1.0 / half.pitch_inertia_kg_m2,
            inv_m_wheel: [1.0 / front.m_wheel_kg, 1.0 / half.rear.m_wheel_kg],
            corners: [
                Plant::new(&corner_vehicle("front", m_body * half.b_m / l, front)),
                Plant::new(&corner_vehicle("rear", m_body * half.a_m / l, &half.rear)),
            ],
        }
    }

    /// The quarter car of corner `i`, as a vehicle (what its control law is resolved on).
    pub fn corner_vehicle(&self, i: usize) -> Vehicle {
        let p = &self.corners[i];
        Vehicle {
            name: ["front", "rear"][i].into(),
            description: String::new(),
            m_body_kg: p.m_body,
            m_wheel_kg: p.m_wheel,
            k_spring_n_per_m: p.k,
            k_tire_n_per_m: p.kt,
            stroke_min_m: p.stroke_min,
            stroke_max_m: p.stroke_max,
            end_stop_n_per_m: (p.k_es != 0.0).then_some(p.k_es),
            tire_lift_off: p.lift_off,
            kind: VehicleKind::Quarter,
        }
    }

    /// Wheelbase `a + b`, m.
    pub fn wheelbase(&self) -> f64 {
        self.a + self.b
    }

    /// The rear wheel's delay behind the front at `speed_m_s`, s.
    pub fn delay_s(&self, speed_m_s: f64) -> f64 {
        self.wheelbase() / speed_m_s
    }

    /// Arm `s_i` of corner `i`: `a` in front, `−b` at the rear.
    #[inline(always)]
    pub fn arm(&self, i: usize) -> f64 {
        if i == FRONT { self.a } else { -self.b }
    }

    /// Whether neither end-stops nor lift-off can make the plant nonlinear.
    pub fn is_linear(&self) -> bool {
        self.corners.iter().all(Plant::is_linear)
    }

    /// The derivative of state `x` for the roads `zr` and the damper forces `fd`, and the
    /// suspension force `Fs + Fd` of each corner.
    #[inline(always)]
    pub fn derivative(&self, x: &[f64; 8], zr: [f64; 2], fd: [f64; 2]) -> [f64; 8] {
        let mut fsus = [0.0; 2];
        let mut wheel = [0.0; 2];
        for i in 0..2 {
            let p = &self.corners[i];
            let zdef = x[0] - self.arm(i) * x[1] - x[2 + i];
            fsus[i] = p.spring_force(zdef) + fd[i];
            wheel[i] = (fsus[i] + p.tire_force(x[2 + i] - zr[i])) * self.inv_m_wheel[i];
        }
        [
            x[4],
            x[5],
            x[6],
            x[7],
            -(fsus[0] + fsus[1]) * self.inv_m_body,
            (self.a * fsus[0] - self.b * fsus[1]) * self.inv_inertia,
            wheel[0],
            wheel[1],
        ]
    }

    /// Suspension deflection and its rate at corner `i`.
    #[inline(always)]
    pub fn deflection(&self, x: &[f64; 8], i: usize) -> (f64, f64) {
        let s = self.arm(i);
        (x[0] - s * x[1] - x[2 + i], x[4] - s * x[5] - x[6 + i])
    }

    /// The linear model with constant damping `c` per corner (end-stops, lift-off left
    /// out): `ẋ = A·x + B·[zr_f, zr_r]`.
    pub fn linear(&self, c: [f64; 2]) -> HalfLinear {
        let mut a = Mat8::zeros();
        let mut b = SMatrix::<f64, 8, 2>::zeros();
        for i in 0..4 {
            a[(i, i + 4)] = 1.0;
        }
        let (m, inertia) = (self.m_body, self.inertia);
        for i in 0..2 {
            let p = &self.corners[i];
            let s = self.arm(i);
            // Suspension force of corner i = k·zdef + c·żdef, with
            // zdef = z − s·θ − zw_i: its gradient over the positions.
            let mut g = [0.0; 4];
            g[0] = 1.0;
            g[1] = -s;
            g[2 + i] = -1.0;
            for (j, gj) in g.iter().enumerate() {
                // Body heave: −F/M; pitch: s·F/I; wheel: F/m_i.
                for (row, w) in [(4, -1.0 / m), (5, s / inertia), (6 + i, 1.0 / p.m_wheel)] {
                    a[(row, j)] += w * p.k * gj;
                    a[(row, j + 4)] += w * c[i] * gj;
                }
            }
            a[(6 + i, 2 + i)] -= p.kt / p.m_wheel;
            b[(6 + i, i)] = p.kt / p.m_wheel;
        }
        HalfLinear {
            a,
            b,
            plant: self.clone(),
        }
    }
}

/// A passive half car as a linear system.
#[derive(Clone, Debug)]
pub struct HalfLinear {
    pub a: Mat8,
    pub b: SMatrix<f64, 8, 2>,
    plant: HalfPlant,
}

impl HalfLinear {
    /// Output row `C` and feed-through `D` (per road input) of `out`: `y = C·x + D·zr`.
    pub fn output(&self, out: HalfOutput) -> (SVector<f64, 8>, [f64; 2]) {
        let p = &self.plant;
        let mut c = SVector::<f64, 8>::zeros();
        let mut d = [0.0; 2];
        let row = |r: usize| self.a.row(r).transpose();
        match out {
            HalfOutput::Heave => c[0] = 1.0,
            HalfOutput::Body(i) => {
                c[0] = 1.0;
                c[1] = -p.arm(i);
            }
            HalfOutput::HeaveAcc => c = row(4),
            HalfOutput::PitchAcc => c = row(5),
            HalfOutput::SeatAcc => c = row(4) - row(5) * p.seat_x,
            HalfOutput::Deflection(i) => {
                c[0] = 1.0;
                c[1] = -p.arm(i);
                c[2 + i] = -1.0;
            }
            HalfOutput::TireDeflection(i) => {
                c[2 + i] = 1.0;
                d[i] = -1.0;
            }
            HalfOutput::TireLoad(i) => {
                let kt = p.corners[i].kt;
                c[2 + i] = -kt;
                d[i] = kt;
            }
        }
        (c, d)
    }

    /// `H(j2πf)` of every output of `outs` for the front road, the rear road being the
    /// front's `delay_s` later: `C·(jωI − A)⁻¹·(B_f + B_r·e^(−jωτ)) + D_f + D_r·e^(−jωτ)`.
    pub fn response(&self, f_hz: f64, delay_s: f64, outs: &[HalfOutput]) -> Vec<Complex<f64>> {
        let w = std::f64::consts::TAU * f_hz;
        let e = Complex::from_polar(1.0, -w * delay_s);
        let m = SMatrix::<Complex<f64>, 8, 8>::identity() * Complex::new(0.0, w)
            - self.a.map(|v| Complex::new(v, 0.0));
        let u: SVector<Complex<f64>, 8> =
            SVector::from_fn(|r, _| Complex::new(self.b[(r, FRONT)], 0.0) + e * self.b[(r, REAR)]);
        let x = m
            .lu()
            .solve(&u)
            .unwrap_or_else(SVector::<Complex<f64>, 8>::zeros);
        outs.iter()
            .map(|&o| {
                let (c, d) = self.output(o);
                let y: Complex<f64> = (0..8).map(|k| x[k] * c[k]).sum();
                y + d[FRONT] + e * d[REAR]
            })
            .collect()
    }
}

/// The kind of a half car's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HalfModeKind {
    /// Body mode whose node lies outside the wheelbase (mostly heave).
    Heave,
    /// Body mode whose node lies within the wheelbase (mostly pitch).
    Pitch,
    /// Wheel hop of a corner.
    WheelHop(usize),
}

/// One mode of the linear half car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfMode {
    pub kind: HalfModeKind,
    /// Undamped natural frequency `|λ|/2π`, Hz.
    pub f_n_hz: f64,
    /// Damping ratio `−Re λ/|λ|`.
    pub zeta: f64,
    /// The eigenvalue.
    pub lambda: Complex<f64>,
    /// For a body mode, where the body does not move: the node's distance ahead of the
    /// centre of gravity, m (`None` for a wheel hop, or a pure heave).
    pub node_x_m: Option<f64>,
}

/// The modes of the linear half car at damping `c` per corner: the eigenvalues of its
/// state matrix with positive imaginary part (or the real ones, overdamped), each
/// classified by its eigenvector (the body modes: heave and pitch by where their node
/// lies; the wheel hops by the wheel that moves most), sorted heave, pitch, front hop,
/// rear hop.
pub fn modes(plant: &HalfPlant, c: [f64; 2]) -> Vec<HalfMode> {
    let lin = plant.linear(c);
    let ac = lin.a.map(|v| Complex::new(v, 0.0));
    // A bounded Schur iteration: a badly scaled matrix must not loop for ever.
    let Some(schur) = nalgebra::Schur::try_new(lin.a, 1e-14, 10_000) else {
        return Vec::new();
    };
    let eig: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    // One of each conjugate pair; real eigenvalues come in pairs of an overdamped mode:
    // keep the slower of each two.
    let mut picked: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im > 1e-9).collect();
    let mut reals: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im.abs() <= 1e-9).collect();
    reals.sort_by(|x, y| y.re.total_cmp(&x.re));
    for pair in reals.chunks(2) {
        picked.push(pair[0]);
    }
    // The eigenvector of each eigenvalue, by inverse iteration. A repeated eigenvalue (equal
    // corners with I = M·a·b: heave and pitch at one frequency, both hops at another) has
    // a plane of eigenvectors: its copies start from different unit states (heave, then
    // pitch; front wheel, then rear wheel), so they come out as those motions.
    let vector = |l: Complex<f64>, start: usize| {
        let shift = l + Complex::new(1e-9 * l.norm().max(1.0), 0.0);
        let m = ac - SMatrix::<Complex<f64>, 8, 8>::identity() * shift;
        let mut v = SVector::<Complex<f64>, 8>::from_element(Complex::new(1e-8, 0.0));
        v[start] = Complex::new(1.0, 0.0);
        for _ in 0..4 {
            v = m.lu().solve(&v).unwrap_or(v);
            let n = v.norm();
            if n > 0.0 && n.is_finite() {
                v /= Complex::new(n, 0.0);
            }
        }
        v
    };
    struct Shape {
        lambda: Complex<f64>,
        /// Body motion at the axles against the wheels'.
        body: f64,
        front_wheel: f64,
        rear_wheel: f64,
        node: Option<f64>,
    }
    let shape = |l: Complex<f64>, start: usize| {
        let v = vector(l, start);
        let (z, th) = (v[0], v[1]);
        Shape {
            lambda: l,
            body: (z - th * plant.a).norm().max((z + th * plant.b).norm()),
            front_wheel: v[2].norm(),
            rear_wheel: v[3].norm(),
            node: (th.norm() > 1e-9 * z.norm()).then(|| (z / th).re),
        }
    };
    let same = |x: Complex<f64>, y: Complex<f64>| (x - y).norm() <= 1e-7 * x.norm().max(1.0);
    let mut shapes: Vec<Shape> = Vec::new();
    for (k, &l) in picked.iter().enumerate() {
        let copy = picked[..k].iter().filter(|&&e| same(e, l)).count();
        let repeated = picked.iter().filter(|&&e| same(e, l)).count() > 1;
        let first = shape(l, 0);
        let body_like = first.body >= first.front_wheel.max(first.rear_wheel);
        shapes.push(if !repeated {
            first
        } else if body_like {
            shape(l, copy.min(1))
        } else {
            shape(l, 2 + copy.min(1))
        });
    }
    // The two body modes are those where the body moves most against the wheels: of them
    // the heave is the one whose node lies farther from the centre of gravity (outside
    // the wheelbase, or none at all), the pitch the other; of the wheel hops, the front
    // is the one where the front wheel moves more.
    let mut order: Vec<usize> = (0..shapes.len()).collect();
    let ratio = |s: &Shape| s.body / s.front_wheel.max(s.rear_wheel).max(1e-300);
    order.sort_by(|&x, &y| ratio(&shapes[y]).total_cmp(&ratio(&shapes[x])));
    let mut kinds = vec![HalfModeKind::Heave; shapes.len()];
    let far = |s: &Shape| s.node.map_or(f64::INFINITY, f64::abs);
    if let [b0, b1, rest @ ..] = order.as_slice() {
        let (heave, pitch) = if far(&shapes[*b0]) >= far(&shapes[*b1]) {
            (*b0, *b1)
        } else {
            (*b1, *b0)
        };
        kinds[heave] = HalfModeKind::Heave;
        kinds[pitch] = HalfModeKind::Pitch;
        if let [w0, w1] = rest {
            let front_share =
                |s: &Shape| s.front_wheel / (s.front_wheel + s.rear_wheel).max(1e-300);
            let (f, r) = if front_share(&shapes[*w0]) >= front_share(&shapes[*w1]) {
                (*w0, *w1)
            } else {
                (*w1, *w0)
            };
            kinds[f] = HalfModeKind::WheelHop(FRONT);
            kinds[r] = HalfModeKind::WheelHop(REAR);
        }
    }
    let mut out: Vec<HalfMode> = shapes
        .iter()
        .zip(kinds)
        .map(|(s, kind)| {
            let l = s.lambda;
            HalfMode {
                kind,
                f_n_hz: l.norm() / std::f64::consts::TAU,
                zeta: -l.re / l.norm(),
                lambda: l,
                node_x_m: matches!(kind, HalfModeKind::Heave | HalfModeKind::Pitch)
                    .then_some(s.node)
                    .flatten(),
            }
        })
        .collect();
    let rank = |k: HalfModeKind| match k {
        HalfModeKind::Heave => 0,
        HalfModeKind::Pitch => 1,
        HalfModeKind::WheelHop(i) => 2 + i,
    };
    out.sort_by(|x, y| {
        rank(x.kind)
            .cmp(&rank(y.kind))
            .then(x.f_n_hz.total_cmp(&y.f_n_hz))
    });
    out
}
