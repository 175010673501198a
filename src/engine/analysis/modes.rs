//! Natural modes of the linear quarter car at a constant damping coefficient: the body
//! (sprung-mass) and wheel-hop (unsprung-mass) modes from the eigenvalues of the state matrix.

use nalgebra::Complex;
use nalgebra::linalg::Schur;

use crate::model::{LinearModel, Plant};

/// One mode of vibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency `ω_n/2π`, Hz (`|λ|/2π` for a complex pair `λ, λ̄`).
    pub f_n_hz: f64,
    /// Damping ratio, dimensionless: `−Re λ/|λ|` for a complex pair (below 1); for a pair of
    /// real eigenvalues `λa, λb` (overdamped), `ω_n = √(λa·λb)` and
    /// `ζ = −(λa + λb)/(2·ω_n) ≥ 1`.
    pub zeta: f64,
}

/// The two modes of the quarter car at damping `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modes {
    /// The damping coefficient the modes belong to, N·s/m.
    pub c: f64,
    /// The mode of lower `ω_n` (the body mode while the damping is moderate).
    pub body: Mode,
    /// The mode of higher `ω_n` (the wheel-hop mode while the damping is moderate).
    pub wheel_hop: Mode,
}

/// The modes of the linear quarter car (end-stops and lift-off ignored) with the constant
/// damping coefficient `c`, N·s/m, from the eigenvalues of the 4×4 state matrix of
/// [`LinearModel::new`].
///
/// Conjugate eigenvalues form one mode each; when two eigenvalues are real they form one
/// (overdamped) mode, and when all four are real the two of smaller magnitude form one mode
/// and the two of larger magnitude the other. `body` is the mode of lower `ω_n`. With a
/// very large `c` the damper locks the wheel to the body: one mode is then the two masses
/// on the tire, `√(kt/(M+m))`, lightly damped, and the other the overdamped relative
/// motion, `ω_n = √(k·(M+m)/(M·m))`; which of them is `body` follows the order of these two
/// frequencies (for the car preset the locked mode, for the motorcycle preset the
/// overdamped one).
///
/// A plant or `c` that is not finite, or an eigenvalue solver that does not converge,
/// gives NaN frequencies and damping ratios.
pub fn modes(plant: &Plant, c: f64) -> Modes {
    let failed = Modes {
        c,
        body: Mode {
            f_n_hz: f64::NAN,
            zeta: f64::NAN,
        },
        wheel_hop: Mode {
            f_n_hz: f64::NAN,
            zeta: f64::NAN,
        },
    };
    let a = LinearModel::new(plant, c).a;
    if a.iter().any(|v| !v.is_finite()) {
        return failed;
    }
    let Some(schur) = Schur::try_new(a, f64::EPSILON, 10_000) else {
        return failed;
    };
    let eig = schur.complex_eigenvalues();
    if eig.iter().any(|l| !(l.re.is_finite() && l.im.is_finite())) {
        return failed;
    }
    let mut found: Vec<Mode> = eig
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| complex_mode(*l))
        .collect();
    let mut real: Vec<f64> = eig.iter().filter(|l| l.im == 0.0).map(|l| l.re).collect();
    real.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
    for pair in real.chunks_exact(2) {
        found.push(real_pair_mode(pair[0], pair[1]));
    }
    if found.len() != 2 {
        return failed;
    }
    found.sort_by(|x, y| x.f_n_hz.total_cmp(&y.f_n_hz));
    Modes {
        c,
        body: found[0],
        wheel_hop: found[1],
    }
}

/// The mode of the conjugate pair `λ, λ̄`.
fn complex_mode(l: Complex<f64>) -> Mode {
    let w = l.norm();
    Mode {
        f_n_hz: w / std::f64::consts::TAU,
        zeta: if w > 0.0 { -l.re / w } else { 0.0 },
    }
}

/// The mode of two real eigenvalues: `ω_n = √(λa·λb)`, `ζ = −(λa + λb)/(2ω_n)`.
fn real_pair_mode(la: f64, lb: f64) -> Mode {
    let w = (la * lb).abs().sqrt();
    Mode {
        f_n_hz: w / std::f64::consts::TAU,
        zeta: if w > 0.0 { -(la + lb) / (2.0 * w) } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::project::Vehicle;
    use nalgebra::Matrix2;
    use std::f64::consts::TAU;

    /// methods.md §1 presets: (M, m, k, kt).
    const CAR: (f64, f64, f64, f64) = (315.0, 37.5, 29_500.0, 210_000.0);
    const MOTORCYCLE: (f64, f64, f64, f64) = (100.0, 20.0, 10_000.0, 150_000.0);

    fn plant((mb, mw, k, kt): (f64, f64, f64, f64)) -> Plant {
        Plant::new(&Vehicle {
            name: "test".into(),
            description: String::new(),
            m_body_kg: mb,
            m_wheel_kg: mw,
            k_spring_n_per_m: k,
            k_tire_n_per_m: kt,
            stroke_min_m: -0.1,
            stroke_max_m: 0.1,
            end_stop_n_per_m: None,
            tire_lift_off: false,
            kind: crate::project::VehicleKind::Quarter,
        })
    }

    /// The undamped natural frequencies, Hz, from
    /// `ω⁴ − ω²(k/M + (k+kt)/m) + k·kt/(M·m) = 0`.
    fn undamped((mb, mw, k, kt): (f64, f64, f64, f64)) -> (f64, f64) {
        let b = k / mb + (k + kt) / mw;
        let c0 = k * kt / (mb * mw);
        let disc = (b * b - 4.0 * c0).sqrt();
        // The smaller root without cancellation: c0/larger.
        let hi = (b + disc) / 2.0;
        let lo = c0 / hi;
        (lo.sqrt() / TAU, hi.sqrt() / TAU)
    }

    /// `|det(λ²·Mass + λ·C + K)|` for the 2-DOF quarter car `Mass = diag(M, m)`,
    /// `C = c·[[1, −1], [−1, 1]]`, `K = [[k, −k], [−k, k + kt]]`, relative to the same
    /// determinant expansion of the magnitudes `|λ|²·|Mass| + |λ|·|C| + |K|` (the size of its
    /// terms, so the measure is the backward error of `λ`).
    fn residual((mb, mw, k, kt): (f64, f64, f64, f64), c: f64, l: Complex<f64>) -> f64 {
        let mass = Matrix2::new(mb, 0.0, 0.0, mw);
        let damp = Matrix2::new(c, -c, -c, c);
        let stiff = Matrix2::new(k, -k, -k, k + kt);
        let cx = |m: &Matrix2<f64>| m.map(|v| Complex::new(v, 0.0));
        let p = cx(&mass) * (l * l) + cx(&damp) * l + cx(&stiff);
        let det = p[(0, 0)] * p[(1, 1)] - p[(0, 1)] * p[(1, 0)];
        let r = l.norm();
        let bound = mass.abs() * (r * r) + damp.abs() * r + stiff.abs();
        det.norm() / (bound[(0, 0)] * bound[(1, 1)] + bound[(0, 1)] * bound[(1, 0)])
    }

    /// The eigenvalues of a mode: `ω_n·(−ζ ± j√(1−ζ²))`, or for `ζ ≥ 1` the real pair
    /// `−ω_n·(ζ + √(ζ²−1))` and `−ω_n/(ζ + √(ζ²−1))` (their product is `ω_n²`).
    fn eigenvalues(m: Mode) -> [Complex<f64>; 2] {
        let w = TAU * m.f_n_hz;
        if m.zeta < 1.0 {
            let d = (1.0 - m.zeta * m.zeta).sqrt();
            [
                Complex::new(-m.zeta * w, d * w),
                Complex::new(-m.zeta * w, -d * w),
            ]
        } else {
            let s = m.zeta + (m.zeta * m.zeta - 1.0).sqrt();
            [Complex::new(-w * s, 0.0), Complex::new(-w / s, 0.0)]
        }
    }

    #[test]
    fn undamped_modes_match_the_closed_form() {
        for preset in [CAR, MOTORCYCLE] {
            let m = modes(&plant(preset), 0.0);
            let (lo, hi) = undamped(preset);
            assert!((m.body.f_n_hz / lo - 1.0).abs() < 1e-9, "{m:?} vs {lo}");
            assert!(
                (m.wheel_hop.f_n_hz / hi - 1.0).abs() < 1e-9,
                "{m:?} vs {hi}"
            );
            assert!(m.body.zeta.abs() < 1e-9 && m.wheel_hop.zeta.abs() < 1e-9);
            assert_eq!(m.c, 0.0);
        }
    }

    #[test]
    fn damped_modes_solve_the_2dof_problem() {
        for (preset, c) in [
            (CAR, 1500.0),
            (MOTORCYCLE, 1500.0),
            (CAR, 900.0),
            (CAR, 4300.0),
        ] {
            let m = modes(&plant(preset), c);
            for mode in [m.body, m.wheel_hop] {
                assert!(mode.zeta > 0.0 && mode.zeta < 1.0, "{m:?}");
                for l in eigenvalues(mode) {
                    let r = residual(preset, c, l);
                    assert!(r < 1e-8, "{preset:?} c = {c}: λ = {l}, residual {r}");
                }
            }
            // Light to moderate damping keeps each mode near its undamped frequency.
            let (lo, hi) = undamped(preset);
            assert!((m.body.f_n_hz / lo - 1.0).abs() < 0.15, "{m:?} vs {lo}");
            assert!(
                (m.wheel_hop.f_n_hz / hi - 1.0).abs() < 0.15,
                "{m:?} vs {hi}"
            );
        }
    }

    #[test]
    fn very_large_damping_gives_an_overdamped_pair() {
        let c = 1e6;
        for preset in [CAR, MOTORCYCLE] {
            let (mb, mw, k, kt) = preset;
            let m = modes(&plant(preset), c);
            let both = [m.body, m.wheel_hop];
            assert!(
                both.iter()
                    .all(|x| x.f_n_hz.is_finite() && x.zeta.is_finite()),
                "{m:?}"
            );
            let over: Vec<&Mode> = both.iter().filter(|x| x.zeta >= 1.0).collect();
            let locked: Vec<&Mode> = both.iter().filter(|x| x.zeta < 1.0).collect();
            assert_eq!((over.len(), locked.len()), (1, 1), "{m:?}");
            // Locked masses on the tire, and the overdamped relative motion.
            let f_locked = (kt / (mb + mw)).sqrt() / TAU;
            let f_rel = (k * (mb + mw) / (mb * mw)).sqrt() / TAU;
            assert!((locked[0].f_n_hz / f_locked - 1.0).abs() < 0.01, "{m:?}");
            assert!((over[0].f_n_hz / f_rel - 1.0).abs() < 0.01, "{m:?}");
            assert!(m.body.f_n_hz <= m.wheel_hop.f_n_hz);
            for mode in both {
                for l in eigenvalues(mode) {
                    let r = residual(preset, c, l);
                    assert!(r < 1e-8, "{preset:?}: λ = {l}, residual {r}");
                }
            }
        }
    }

    #[test]
    fn motorcycle_preset() {
        let preset = MOTORCYCLE;
        let (lo, hi) = undamped(preset);
        let m = modes(&plant(preset), 900.0);
        assert!((m.body.f_n_hz / lo - 1.0).abs() < 0.15, "{m:?}");
        assert!((m.wheel_hop.f_n_hz / hi - 1.0).abs() < 0.15, "{m:?}");
        for mode in [m.body, m.wheel_hop] {
            for l in eigenvalues(mode) {
                assert!(residual(preset, 900.0, l) < 1e-8);
            }
        }
        let nan = modes(&plant(preset), f64::NAN);
        assert!(nan.body.f_n_hz.is_nan() && nan.wheel_hop.zeta.is_nan());
    }
}
