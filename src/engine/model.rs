//! Quarter-car model (methods.md §1): the nonlinear right-hand side used by the integrator
//! and the linear state-space form used for exact stepping and analytic transfer functions.

use nalgebra::{Complex, SMatrix, SVector};

use crate::project::{GRAVITY, Vehicle};

/// Quarter-car parameters prepared for the inner loop.
#[derive(Clone, Debug)]
pub struct Plant {
    pub m_body: f64,
    pub m_wheel: f64,
    pub k: f64,
    pub kt: f64,
    pub stroke_min: f64,
    pub stroke_max: f64,
    /// End-stop stiffness, 0 when the vehicle has no end-stop.
    pub k_es: f64,
    pub lift_off: bool,
    /// Static tire load `(M+m)·g`, N.
    pub static_load: f64,
    inv_m_body: f64,
    inv_m_wheel: f64,
}

impl Plant {
    pub fn new(v: &Vehicle) -> Plant {
        Plant {
            m_body: v.m_body_kg,
            m_wheel: v.m_wheel_kg,
            k: v.k_spring_n_per_m,
            kt: v.k_tire_n_per_m,
            stroke_min: v.stroke_min_m,
            stroke_max: v.stroke_max_m,
            k_es: v.end_stop_n_per_m.unwrap_or(0.0),
            lift_off: v.tire_lift_off,
            static_load: (v.m_body_kg + v.m_wheel_kg) * GRAVITY,
            inv_m_body: 1.0 / v.m_body_kg,
            inv_m_wheel: 1.0 / v.m_wheel_kg,
        }
    }

    /// True when neither end-stops nor lift-off can make the plant nonlinear.
    pub(crate) fn is_linear(&self) -> bool {
        self.k_es == 0.0 && !self.lift_off
    }

    /// Spring force `Fs(zdef)` including the end-stops.
    #[inline(always)]
    pub(crate) fn spring_force(&self, zdef: f64) -> f64 {
        let mut f = self.k * zdef;
        if self.k_es != 0.0 {
            if zdef > self.stroke_max {
                f += self.k_es * (zdef - self.stroke_max);
            } else if zdef < self.stroke_min {
                f += self.k_es * (zdef - self.stroke_min);
            }
        }
        f
    }

    /// Tire force on the wheel `Ft(zdeft)` (relative to static equilibrium).
    #[inline(always)]
    pub(crate) fn tire_force(&self, zdeft: f64) -> f64 {
        let f = -self.kt * zdeft;
        if self.lift_off && f < -self.static_load {
            -self.static_load
        } else {
            f
        }
    }

    /// Normal load `Fn = (M+m)g - kt·zdeft`; with lift-off it cannot go below zero.
    #[inline(always)]
    pub(crate) fn normal_load(&self, zdeft: f64) -> f64 {
        let f = self.static_load - self.kt * zdeft;
        if self.lift_off { f.max(0.0) } else { f }
    }

    /// Chassis and wheel accelerations for state `[z, ż, zt, żt]`, road `zr` and damping `c`.
    #[inline(always)]
    pub(crate) fn accelerations(&self, x: &[f64; 4], zr: f64, c: f64) -> (f64, f64) {
        self.accelerations_with_force(x, zr, c * (x[1] - x[3]))
    }

    /// Chassis and wheel accelerations for state `[z, ż, zt, żt]`, road `zr` and damper
    /// force `fd` (positive when it pulls the chassis down, as `c·żdef` does).
    #[inline(always)]
    pub(crate) fn accelerations_with_force(&self, x: &[f64; 4], zr: f64, fd: f64) -> (f64, f64) {
        let zdef = x[0] - x[2];
        let fs = self.spring_force(zdef);
        let ft = self.tire_force(x[2] - zr);
        (
            (-fs - fd) * self.inv_m_body,
            (fs + fd + ft) * self.inv_m_wheel,
        )
    }

    /// Body mode of the linear model, Hz (undamped approximation).
    pub fn body_mode_hz(&self) -> f64 {
        (self.k * self.kt / ((self.k + self.kt) * self.m_body)).sqrt() / std::f64::consts::TAU
    }

    /// Wheel-hop mode of the linear model, Hz (undamped approximation).
    pub fn wheel_hop_hz(&self) -> f64 {
        ((self.k + self.kt) / self.m_wheel).sqrt() / std::f64::consts::TAU
    }
}

pub type Mat4 = SMatrix<f64, 4, 4>;
pub(crate) type Vec4 = SVector<f64, 4>;

/// Linear passive model `ẋ = A x + B zr`, `y = C x + D zr` with `x = [z, ż, zt, żt]` and
/// outputs `[z, z̈, zdeft, zdef]` (the order of `analysis::FR_OUTPUTS`).
#[derive(Clone, Debug)]
pub struct LinearModel {
    pub a: Mat4,
    pub b: Vec4,
    pub c: SMatrix<f64, 4, 4>,
    pub d: Vec4,
}

impl LinearModel {
    /// The linear model of `plant` with a constant damping coefficient `c` (end-stops and
    /// lift-off ignored).
    pub fn new(plant: &Plant, c: f64) -> LinearModel {
        let (mb, mw, k, kt) = (plant.m_body, plant.m_wheel, plant.k, plant.kt);
        #[rustfmt::skip]
        let a = Mat4::new(
            0.0, 1.0, 0.0, 0.0,
            -k / mb, -c / mb, k / mb, c / mb,
            0.0, 0.0, 0.0, 1.0,
            k / mw, c / mw, -(k + kt) / mw, -c / mw,
        );
        let b = Vec4::new(0.0, 0.0, 0.0, kt / mw);
        #[rustfmt::skip]
        let cm = SMatrix::<f64, 4, 4>::new(
            1.0, 0.0, 0.0, 0.0,
            -k / mb, -c / mb, k / mb, c / mb,
            0.0, 0.0, 1.0, 0.0,
            1.0, 0.0, -1.0, 0.0,
        );
        // zdeft = zt - zr, every other output has no direct feed-through.
        let d = Vec4::new(0.0, 0.0, -1.0, 0.0);
        LinearModel { a, b, c: cm, d }
    }

    /// `H(j2πf) = C (jωI - A)⁻¹ B + D` for the four outputs.
    pub fn frequency_response(&self, f_hz: f64) -> [Complex<f64>; 4] {
        let w = std::f64::consts::TAU * f_hz;
        let jw = Complex::new(0.0, w);
        let m: SMatrix<Complex<f64>, 4, 4> =
            SMatrix::<Complex<f64>, 4, 4>::identity() * jw - self.a.map(|v| Complex::new(v, 0.0));
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = m
            .lu()
            .solve(&b)
            .unwrap_or_else(SVector::<Complex<f64>, 4>::zeros);
        let y = self.c.map(|v| Complex::new(v, 0.0)) * x;
        [
            y[0] + self.d[0],
            y[1] + self.d[1],
            y[2] + self.d[2],
            y[3] + self.d[3],
        ]
    }

    /// `|H(j2πf)|²` for the four outputs: the exact variance gain of the linear model.
    pub fn variance_gain(&self, f_hz: f64) -> [f64; 4] {
        self.frequency_response(f_hz).map(|h| h.norm_sqr())
    }
}

/// The first frequency above `f_start` where the linear chassis-acceleration responses with
/// `c_a` and `c_b` cross (default cross-over of the mixed SH-ADD law), or `None`.
pub fn acceleration_crossover_hz(plant: &Plant, c_a: f64, c_b: f64, f_start: f64) -> Option<f64> {
    let la = LinearModel::new(plant, c_a);
    let lb = LinearModel::new(plant, c_b);
    let diff = |f: f64| la.variance_gain(f)[1] - lb.variance_gain(f)[1];
    let ratio = 1.01_f64;
    let mut f0 = f_start;
    let mut d0 = diff(f0);
    while f0 < 1000.0 {
        let f1 = f0 * ratio;
        let d1 = diff(f1);
        if d0 == 0.0 {
            return Some(f0);
        }
        if d0.signum() != d1.signum() {
            let (mut lo, mut hi, mut dlo) = (f0, f1, d0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let dm = diff(mid);
                if dm.signum() == dlo.signum() {
                    lo = mid;
                    dlo = dm;
                } else {
                    hi = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        f0 = f1;
        d0 = d1;
    }
    None
}
