//! The clipped-optimal LQ law (methods.md §13): the continuous algebraic Riccati equation with
//! a cross term, its solution by the matrix sign function of the Hamiltonian refined by
//! Newton–Kleinman steps, and the gain of the quarter car for the four weights.
//!
//! State `x = [zdef, ż, zdeft, żt]`, input the damper force `u` (the `Fd = c·żdef` that
//! `Plant::accelerations` applies): `ẋ = A0·x + Bu·u + E·żr`. The cost
//! `∫(q_a·z̈² + q_d·zdef² + q_t·zdeft² + r·u²)dt` with `z̈ = C1·x + D1·u` gives
//! `Q = q_a·C1ᵀC1 + diag(q_d, 0, q_t, 0)`, `N = q_a·C1ᵀD1`, `R = q_a·D1² + r`, and the
//! optimal force `u* = −K·x`, `K = R⁻¹(BuᵀP + Nᵀ)`.

use nalgebra::{Complex, DMatrix, SMatrix, SVector, Schur};

use crate::model::Plant;
use crate::project::LqWeights;

pub type Mat4 = SMatrix<f64, 4, 4>;
pub(crate) type Vec4 = SVector<f64, 4>;
type Mat8 = SMatrix<f64, 8, 8>;
type Mat16 = SMatrix<f64, 16, 16>;

/// Below this suspension velocity (m/s) the clipped LQ law commands `c_min` (methods.md §13):
/// the coefficient `u*/żdef` is meaningless when `żdef` is this small.
pub const LQ_MIN_DEFLECTION_RATE: f64 = 1e-6;

/// Largest relative residual of an accepted Riccati solution (residual norm over the sum of
/// the norms of the equation's terms).
pub(crate) const MAX_RELATIVE_RESIDUAL: f64 = 1e-9;

/// Newton iterations of the sign function before it is declared not converging.
const SIGN_MAX_ITERATIONS: usize = 100;

/// QR sweeps of an eigenvalue computation before it is declared not converging.
const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// A single-input LQ problem with a cross term: minimise `∫(xᵀQx + 2xᵀN·u + R·u²)dt`
/// subject to `ẋ = A·x + B·u`.
#[derive(Clone, Debug, PartialEq)]
pub struct LqProblem {
    pub a: Mat4,
    pub b: Vec4,
    pub q: Mat4,
    pub n: Vec4,
    pub r: f64,
}

/// The stabilizing solution `P` of the Riccati equation and its gain.
#[derive(Clone, Debug, PartialEq)]
pub struct CareSolution {
    /// Symmetric positive semi-definite solution.
    pub p: Mat4,
    /// `K = R⁻¹(BᵀP + Nᵀ)`: the optimal input is `u* = −K·x`.
    pub k: Vec4,
    /// Relative residual of `P` (see [`LqProblem::relative_residual`]).
    pub residual: f64,
}

impl LqProblem {
    /// The quarter car's problem for the four weights, in the state `[zdef, ż, zdeft, żt]`.
    pub fn quarter_car(plant: &Plant, w: &LqWeights) -> LqProblem {
        let (mb, mw, k, kt) = (plant.m_body, plant.m_wheel, plant.k, plant.kt);
        #[rustfmt::skip]
        let a = Mat4::new(
            0.0, 1.0, 0.0, -1.0,
            -k / mb, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            k / mw, 0.0, -kt / mw, 0.0,
        );
        let b = Vec4::new(0.0, -1.0 / mb, 0.0, 1.0 / mw);
        // z̈ = C1·x + D1·u.
        let c1 = Vec4::new(-k / mb, 0.0, 0.0, 0.0);
        let d1 = -1.0 / mb;
        let mut q = c1 * c1.transpose() * w.q_a;
        q[(0, 0)] += w.q_d;
        q[(2, 2)] += w.q_t;
        let n = c1 * (w.q_a * d1);
        let r = w.q_a * d1 * d1 + w.r;
        LqProblem { a, b, q, n, r }
    }

    /// The gain `K = R⁻¹(BᵀP + Nᵀ)` of a solution `p`.
    pub fn gain(&self, p: &Mat4) -> Vec4 {
        (p * self.b + self.n) / self.r
    }

    /// `AᵀP + PA − (PB+N)R⁻¹(BᵀP+Nᵀ) + Q`.
    pub fn residual(&self, p: &Mat4) -> Mat4 {
        let pbn = p * self.b + self.n;
        self.a.transpose() * p + p * self.a - pbn * pbn.transpose() / self.r + self.q
    }

    /// The residual's Frobenius norm over the sum of the norms of the four terms.
    pub fn relative_residual(&self, p: &Mat4) -> f64 {
        let pbn = p * self.b + self.n;
        let scale = (self.a.transpose() * p).norm()
            + (p * self.a).norm()
            + (pbn * pbn.transpose() / self.r).norm()
            + self.q.norm();
        let res = self.residual(p).norm();
        if scale > 0.0 { res / scale } else { res }
    }

    /// Solve the Riccati equation for its stabilizing solution.
    pub fn solve(&self) -> Result<CareSolution, String> {
        solve_care(self)
    }
}

/// The stabilizing solution of `AᵀP + PA − (PB+N)R⁻¹(BᵀP+Nᵀ) + Q = 0`.
///
/// The cross term is removed first (`Â = A − B·R⁻¹Nᵀ`, `Q̂ = Q − N·R⁻¹Nᵀ`); the stable
/// invariant subspace of the Hamiltonian `[[Â, −BR⁻¹Bᵀ], [−Q̂, −Âᵀ]]` comes from its matrix
/// sign function (Newton iteration with determinant scaling), `P` from that subspace, and
/// Newton–Kleinman steps (one Lyapunov equation each, solved as its 16×16 Kronecker system)
/// bring the residual to rounding level.
pub(crate) fn solve_care(pr: &LqProblem) -> Result<CareSolution, String> {
    let finite = pr.a.iter().all(|v| v.is_finite())
        && pr.b.iter().all(|v| v.is_finite())
        && pr.q.iter().all(|v| v.is_finite())
        && pr.n.iter().all(|v| v.is_finite())
        && pr.r.is_finite();
    if !finite {
        return Err(
            "the LQ problem has non-finite coefficients (check the vehicle and the \
                    weights)"
                .into(),
        );
    }
    if pr.r.is_nan() || pr.r <= 0.0 {
        return Err(format!(
            "the input weight R = q_a·D1² + r must be positive, got {:e}",
            pr.r
        ));
    }
    let a_hat = pr.a - pr.b * pr.n.transpose() / pr.r;
    let q_hat = pr.q - pr.n * pr.n.transpose() / pr.r;
    let g = pr.b * pr.b.transpose() / pr.r;
    // Scaling the whole cost by `λ` scales `P` by `λ` and leaves `K` alone; `λ` is chosen so
    // that the Hamiltonian's two off-diagonal blocks have the same norm, which keeps the
    // sign iteration well conditioned when the weights are far from the plant's scale.
    let lambda = match (g.norm(), q_hat.norm()) {
        (gn, qn) if gn > 0.0 && qn > 0.0 && (gn / qn).is_normal() => (gn / qn).sqrt(),
        _ => 1.0,
    };
    let mut h = Mat8::zeros();
    h.fixed_view_mut::<4, 4>(0, 0).copy_from(&a_hat);
    h.fixed_view_mut::<4, 4>(0, 4).copy_from(&(-g / lambda));
    h.fixed_view_mut::<4, 4>(4, 0).copy_from(&(-q_hat * lambda));
    h.fixed_view_mut::<4, 4>(4, 4)
        .copy_from(&(-a_hat.transpose()));

    // Eigenvalues on (or at rounding distance of) the imaginary axis: no stabilizing
    // solution exists.
    let h_norm = h.norm();
    let axis_distance = eigenvalues(&h)?
        .iter()
        .map(|l| l.re.abs())
        .fold(f64::INFINITY, f64::min);
    if axis_distance.is_nan() || axis_distance <= 1e-14 * h_norm {
        return Err(not_stabilizing(
            "the Hamiltonian has eigenvalues on the imaginary axis",
        ));
    }

    let w = sign(&h)?;
    // W·[I; P] = −[I; P] on the stable subspace: [W12; W22 + I]·P = −[W11 + I; W21].
    let mut lhs = SMatrix::<f64, 8, 4>::zeros();
    let mut rhs = SMatrix::<f64, 8, 4>::zeros();
    lhs.fixed_view_mut::<4, 4>(0, 0)
        .copy_from(&w.fixed_view::<4, 4>(0, 4));
    lhs.fixed_view_mut::<4, 4>(4, 0)
        .copy_from(&(w.fixed_view::<4, 4>(4, 4) + Mat4::identity()));
    rhs.fixed_view_mut::<4, 4>(0, 0)
        .copy_from(&(-(w.fixed_view::<4, 4>(0, 0) + Mat4::identity())));
    rhs.fixed_view_mut::<4, 4>(4, 0)
        .copy_from(&(-w.fixed_view::<4, 4>(4, 0)));
    // Least squares through the normal equations of the (full column rank) 8×4 system.
    let normal = lhs.transpose() * lhs;
    let p = normal
        .cholesky()
        .map(|c| c.solve(&(lhs.transpose() * rhs)))
        .ok_or_else(|| not_stabilizing("the stable invariant subspace has no graph form"))?;
    let mut p = symmetric(&p) / lambda;
    if !p.iter().all(|v| v.is_finite()) {
        return Err("the Riccati solution came out non-finite".into());
    }

    // Newton–Kleinman refinement: each step is the Lyapunov equation of the current gain.
    let mut residual = pr.relative_residual(&p);
    for _ in 0..4 {
        if residual <= 1e-14 {
            break;
        }
        let Some(next) = newton_kleinman_step(pr, &p) else {
            break;
        };
        let r = pr.relative_residual(&next);
        if r.is_nan() || r >= residual {
            break;
        }
        p = next;
        residual = r;
    }
    if residual.is_nan() || residual > MAX_RELATIVE_RESIDUAL {
        return Err(format!(
            "the Riccati equation did not converge (relative residual {residual:.1e}, \
             allowed {MAX_RELATIVE_RESIDUAL:.0e}); the weights may be too far apart"
        ));
    }
    let k = pr.gain(&p);
    let closed = pr.a - pr.b * k.transpose();
    let slowest = eigenvalues(&closed)?
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if slowest.is_nan() || slowest >= 0.0 {
        return Err(not_stabilizing("the closed loop A − B·K is not stable"));
    }
    Ok(CareSolution { p, k, residual })
}

/// Eigenvalues by a real Schur decomposition with a bounded number of QR sweeps (the
/// unbounded one can loop for ever on a badly scaled matrix).
fn eigenvalues<const N: usize>(m: &SMatrix<f64, N, N>) -> Result<Vec<Complex<f64>>, String> {
    let m = DMatrix::from_column_slice(N, N, m.as_slice());
    Schur::try_new(m, f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .map(|s| s.complex_eigenvalues().iter().copied().collect())
        .ok_or_else(|| {
            "the eigenvalue computation of the Riccati solver did not converge (the vehicle \
             and the weights are too badly scaled)"
                .to_string()
        })
}

fn not_stabilizing(why: &str) -> String {
    format!(
        "the Riccati equation has no stabilizing solution: {why} (the plant is not \
         stabilizable or the weights do not observe every mode: q_d must be > 0 and not \
         negligible against the other weights)"
    )
}

fn symmetric(p: &Mat4) -> Mat4 {
    (p + p.transpose()) * 0.5
}

/// `sign(H)` by the scaled Newton iteration `Z ← (Z/c + c·Z⁻¹)/2`, `c = |det Z|^(1/8)`.
fn sign(h: &Mat8) -> Result<Mat8, String> {
    let mut z = *h;
    let mut scaled = true;
    let mut last_change = f64::INFINITY;
    for _ in 0..SIGN_MAX_ITERATIONS {
        let lu = z.lu();
        let inv = lu
            .try_inverse()
            .ok_or_else(|| not_stabilizing("the sign iteration met a singular matrix"))?;
        let c = if scaled {
            let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
            (log_det / 8.0).exp()
        } else {
            1.0
        };
        if !(c.is_finite() && c > 0.0) {
            return Err("the sign iteration of the Riccati solver overflowed".into());
        }
        let next = (z / c + inv * c) * 0.5;
        if !next.iter().all(|v| v.is_finite()) {
            return Err("the sign iteration of the Riccati solver overflowed".into());
        }
        let change = (next - z).norm();
        let size = next.norm();
        z = next;
        // Scaling speeds up the first iterations; the last ones converge quadratically
        // without it.
        if change <= 1e-2 * size {
            scaled = false;
        }
        if change <= 1e-13 * size {
            return Ok(z);
        }
        // Once converging quadratically, a change that stops shrinking is the rounding floor
        // of an ill-conditioned matrix: take it (the Newton–Kleinman steps and the residual
        // test that follow decide whether it is good enough).
        if !scaled && change <= 1e-6 * size && change >= last_change {
            return Ok(z);
        }
        last_change = change;
    }
    Err(not_stabilizing("the sign iteration did not converge"))
}

/// One Newton–Kleinman step from `p`: with `K = R⁻¹(BᵀP + Nᵀ)` and `Ak = A − B·K`, the
/// solution of `AkᵀX + X·Ak + Q − N·K − KᵀNᵀ + KᵀRK = 0`. `None` when the Kronecker
/// system is singular (the gain does not stabilize).
fn newton_kleinman_step(pr: &LqProblem, p: &Mat4) -> Option<Mat4> {
    let k = pr.gain(p);
    let ak = pr.a - pr.b * k.transpose();
    let qk = pr.q - pr.n * k.transpose() - k * pr.n.transpose() + k * k.transpose() * pr.r;
    let x = lyapunov(&ak, &qk)?;
    x.iter().all(|v| v.is_finite()).then(|| symmetric(&x))
}

/// `X` with `AᵀX + X·A + Q = 0`, from its Kronecker form `(I⊗Aᵀ + Aᵀ⊗I)·vec X = −vec Q`
/// (`vec` stacks columns: `X[(i, j)]` is entry `i + 4j`).
pub fn lyapunov(a: &Mat4, q: &Mat4) -> Option<Mat4> {
    let mut m = Mat16::zeros();
    for i in 0..4 {
        for j in 0..4 {
            let row = i + 4 * j;
            for k in 0..4 {
                // (AᵀX)[(i, j)] = Σ_k A[(k, i)]·X[(k, j)]
                m[(row, k + 4 * j)] += a[(k, i)];
                // (XA)[(i, j)] = Σ_k X[(i, k)]·A[(k, j)]
                m[(row, i + 4 * k)] += a[(k, j)];
            }
        }
    }
    let rhs = SVector::<f64, 16>::from_iterator(q.iter().map(|v| -v));
    let v = m.lu().solve(&rhs)?;
    Some(Mat4::from_iterator(v.iter().copied()))
}

/// The LQ gain `K = [K1, K2, K3, K4]` of `plant` for the weights `w` (units N/m, N·s/m,
/// N/m, N·s/m): the optimal damper force is `u* = −K·[zdef, ż, zdeft, żt]`.
pub fn lq_gain(plant: &Plant, w: &LqWeights) -> Result<[f64; 4], String> {
    let weights = [w.q_a, w.q_d, w.q_t, w.r];
    if !weights.iter().all(|x| x.is_finite() && *x >= 0.0) {
        return Err(format!(
            "the LQ weights must be finite and non-negative, got q_a = {}, q_d = {}, \
             q_t = {}, r = {}",
            w.q_a, w.q_d, w.q_t, w.r
        ));
    }
    if w.q_d.is_nan() || w.q_d <= 0.0 {
        return Err("the LQ problem is degenerate without a zdef weight: q_d must be > 0".into());
    }
    let s = LqProblem::quarter_car(plant, w).solve()?;
    Ok([s.k[0], s.k[1], s.k[2], s.k[3]])
}

/// The clipped-optimal coefficient for gain `k` and state `x = [zdef, ż, zdeft, żt]`:
/// `c_min` when `|żdef| < 1e-6 m/s`, else `c* = u*/żdef` with `u* = −K·x`, clamped to
/// `[c_min, c_max]` when positive and `c_min` otherwise (a semi-active damper cannot push).
#[inline(always)]
pub(crate) fn clipped_coefficient(
    k: &[f64; 4],
    x: &[f64; 4],
    zdef_dot: f64,
    c_min: f64,
    c_max: f64,
) -> f64 {
    if zdef_dot.is_nan() || zdef_dot.abs() < LQ_MIN_DEFLECTION_RATE {
        return c_min;
    }
    let u = -(k[0] * x[0] + k[1] * x[1] + k[2] * x[2] + k[3] * x[3]);
    let c = u / zdef_dot;
    // max/min rather than clamp: never a panic, whatever the bounds.
    if c > 0.0 {
        c.max(c_min).min(c_max)
    } else {
        c_min
    }
}

/// "K1 = 0 N/m, K2 = -1374.9 N·s/m, K3 = -8224.5 N/m, K4 = 113.64 N·s/m": five significant
/// digits, a component below 1e-9 of the largest shown as 0.
pub fn gain_text(k: &[f64; 4]) -> String {
    let big = k.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let units = ["N/m", "N·s/m", "N/m", "N·s/m"];
    k.iter()
        .zip(units)
        .enumerate()
        .map(|(j, (v, u))| {
            let v = if v.abs() < 1e-9 * big { 0.0 } else { *v };
            format!("K{} = {} {u}", j + 1, significant(v, 5))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `x` with `digits` significant digits, trailing zeros removed.
fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exp = x.abs().log10().floor() as i32;
    if !(-4..9).contains(&exp) {
        return format!("{:.*e}", (digits - 1).max(0) as usize, x);
    }
    let decimals = (digits - 1 - exp).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
