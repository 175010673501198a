//! The clipped-optimal LQ law on the half car's whole state, two forces (halfcar.md).
//!
//! State `x = [zdef_f, zdef_r, zdeft_f, zdeft_r, ż, θ̇, żw_f, żw_r]` (the road enters only
//! through its rate, a disturbance the design leaves out), inputs the two damper forces
//! `u = [Fd_f, Fd_r]` (positive pulling the body down, as `c·żdef` does). The cost
//! `∫(q_a·a_c² + q_d·Σzdef² + q_t·Σzdeft² + r·Σu²)dt`, `a_c` the comfort acceleration (at
//! the seat or the heave's), gives `Q`, the cross term `N` and `R`; the stabilising solution
//! `P` of the Riccati equation gives `u* = −K·x`, `K = R⁻¹(BᵀP + Nᵀ)`. Each corner's damper
//! then applies the clipped coefficient of its own row.
//!
//! The Riccati equation is solved by the matrix sign function of the Hamiltonian (Newton
//! iteration with determinant scaling), refined by Newton–Kleinman steps (a Lyapunov
//! equation each, as its Kronecker system), and checked: relative residual and a stable
//! closed loop.

use nalgebra::DMatrix;

use super::{HalfPlant, REAR};
use crate::project::{ComfortPoint, LqWeights};

/// Largest relative residual of an accepted solution.
const MAX_RELATIVE_RESIDUAL: f64 = 1e-8;

/// An LQ problem `(A, B, Q, N, R)`.
type Problem = (
    DMatrix<f64>,
    DMatrix<f64>,
    DMatrix<f64>,
    DMatrix<f64>,
    DMatrix<f64>,
);

/// The LQ problem of `plant` for the weights `w`.
fn problem(plant: &HalfPlant, w: &LqWeights) -> Problem {
    let (m, inertia) = (plant.m_body, plant.inertia);
    let arm = [plant.a, -plant.b];
    let mut a = DMatrix::zeros(8, 8);
    let mut b = DMatrix::zeros(8, 2);
    // Positions: d/dt zdef_i = ż − s_i·θ̇ − żw_i, d/dt zdeft_i = żw_i (− żr_i).
    for i in 0..2 {
        a[(i, 4)] = 1.0;
        a[(i, 5)] = -arm[i];
        a[(i, 6 + i)] = -1.0;
        a[(2 + i, 6 + i)] = 1.0;
    }
    // Velocities: the suspension force k_i·zdef_i + u_i pulls the body down at its arm and
    // the wheel up; the tire pushes the wheel by −kt_i·zdeft_i.
    for i in 0..2 {
        let p = &plant.corners[i];
        for (row, g) in [
            (4, -1.0 / m),
            (5, arm[i] / inertia),
            (6 + i, 1.0 / p.m_wheel),
        ] {
            a[(row, i)] += g * p.k;
            b[(row, i)] += g;
        }
        a[(6 + i, 2 + i)] -= p.kt / p.m_wheel;
    }
    // The comfort acceleration a_c = C1·x + D1·u.
    let seat = match plant.comfort_at {
        ComfortPoint::Seat => plant.seat_x,
        ComfortPoint::Heave => 0.0,
    };
    let c1 = a.row(4) - a.row(5) * seat;
    let d1 = b.row(4) - b.row(5) * seat;
    let mut q = c1.transpose() * &c1 * w.q_a;
    for i in 0..2 {
        q[(i, i)] += w.q_d;
        q[(2 + i, 2 + i)] += w.q_t;
    }
    let n = c1.transpose() * &d1 * w.q_a;
    let r = d1.transpose() * &d1 * w.q_a + DMatrix::identity(2, 2) * w.r;
    (a, b, q, n, r)
}

/// `X` with `AᵀX + X·A + Q = 0`, from the Kronecker form; `None` when singular.
fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let at = a.transpose();
    let mut k = DMatrix::zeros(n * n, n * n);
    // vec(AᵀX + XA) = (I⊗Aᵀ + Aᵀ⊗I)·vec X, vec stacking columns (X[(i, j)] at i + n·j).
    for j in 0..n {
        for i in 0..n {
            let row = i + n * j;
            for l in 0..n {
                k[(row, l + n * j)] += at[(i, l)];
                k[(row, i + n * l)] += at[(j, l)];
            }
        }
    }
    let rhs = DMatrix::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let x = k.lu().solve(&rhs)?;
    let x = DMatrix::from_fn(n, n, |i, j| x[(i + n * j, 0)]);
    Some((&x + x.transpose()) * 0.5)
}

/// The gain rows `K` (front, rear) of the half car's LQ law for the weights `w`: the
/// optimal forces are `u* = −K·[zdef_f, zdef_r, zdeft_f, zdeft_r, ż, θ̇, żw_f, żw_r]`.
/// Fails when the Riccati equation has no usable stabilising solution.
pub fn half_lq_gain(plant: &HalfPlant, w: &LqWeights) -> Result<[[f64; 8]; 2], String> {
    let (a, b, q, n, r) = problem(plant, w);
    // With two forces, q_a weights one combination of them only: r must weight both.
    if w.r.is_nan() || w.r <= 0.0 {
        return Err(format!(
            "with a damper on each axle the force weight r must be > 0 (q_a weights only \
             one combination of the two forces), got r = {:?}",
            w.r
        ));
    }
    let rinv = r
        .clone()
        .try_inverse()
        .ok_or("the LQ input weight R is singular (q_a and r cannot both be 0)")?;
    let ah = &a - &b * &rinv * n.transpose();
    let qh = &q - &n * &rinv * n.transpose();
    let g = &b * &rinv * b.transpose();
    let mut h = DMatrix::zeros(16, 16);
    h.view_mut((0, 0), (8, 8)).copy_from(&ah);
    h.view_mut((0, 8), (8, 8)).copy_from(&(-&g));
    h.view_mut((8, 0), (8, 8)).copy_from(&(-&qh));
    h.view_mut((8, 8), (8, 8)).copy_from(&(-ah.transpose()));
    // sign(H) by the scaled Newton iteration.
    let scale = h.norm().max(1.0);
    let mut z = &h / scale;
    let mut converged = false;
    for _ in 0..100 {
        let zi = z
            .clone()
            .try_inverse()
            .ok_or("the Hamiltonian has eigenvalues on the imaginary axis")?;
        let det = z.determinant().abs();
        let c = if det.is_finite() && det > 0.0 {
            det.powf(1.0 / 16.0)
        } else {
            1.0
        };
        let next = (&z / c + &zi * c) * 0.5;
        let change = (&next - &z).norm();
        z = next;
        if change <= 1e-13 * z.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err("the sign function of the Hamiltonian does not converge".into());
    }
    // The stable invariant subspace: [W12; W22 + I]·P = −[W11 + I; W21].
    let eye = DMatrix::<f64>::identity(8, 8);
    let mut lhs = DMatrix::zeros(16, 8);
    lhs.view_mut((0, 0), (8, 8))
        .copy_from(&z.view((0, 8), (8, 8)));
    lhs.view_mut((8, 0), (8, 8))
        .copy_from(&(z.view((8, 8), (8, 8)) + &eye));
    let mut rhs = DMatrix::zeros(16, 8);
    rhs.view_mut((0, 0), (8, 8))
        .copy_from(&(-(z.view((0, 0), (8, 8)) + &eye)));
    rhs.view_mut((8, 0), (8, 8))
        .copy_from(&(-z.view((8, 0), (8, 8))));
    let normal = lhs.transpose() * &lhs;
    let mut p = normal
        .lu()
        .solve(&(lhs.transpose() * rhs))
        .ok_or("no stabilising solution of the Riccati equation")?;
    p = (&p + p.transpose()) * 0.5;
    let gain = |p: &DMatrix<f64>| &rinv * (b.transpose() * p + n.transpose());
    // Newton–Kleinman refinement.
    for _ in 0..3 {
        let k = gain(&p);
        let ak = &a - &b * &k;
        let qk = &q - &n * &k - k.transpose() * n.transpose() + k.transpose() * &r * &k;
        match lyapunov(&ak, &qk) {
            Some(x) => p = x,
            None => break,
        }
    }
    let k = gain(&p);
    let pbn = &p * &b + &n;
    let residual = a.transpose() * &p + &p * &a - &pbn * &rinv * pbn.transpose() + &q;
    let size =
        (a.transpose() * &p).norm() * 2.0 + (&pbn * &rinv * pbn.transpose()).norm() + q.norm();
    let rel = residual.norm() / size.max(f64::MIN_POSITIVE);
    if rel.is_nan() || rel > MAX_RELATIVE_RESIDUAL {
        return Err(format!(
            "the Riccati solution is not accurate enough (relative residual {rel:.1e})"
        ));
    }
    let closed = &a - &b * &k;
    let stable = nalgebra::Schur::try_new(closed, 1e-14, 10_000)
        .map(|s| s.complex_eigenvalues().iter().all(|l| l.re < 0.0))
        .unwrap_or(false);
    if !stable {
        return Err("the LQ gain does not stabilise the half car".into());
    }
    let row = |i: usize| std::array::from_fn(|j| k[(i, j)]);
    Ok([row(0), row(REAR)])
}

/// The relative LQ state of a half-car state `x = [z, θ, zw_f, zw_r, ż, θ̇, żw_f, żw_r]`
/// on roads `zr`.
#[inline(always)]
pub fn lq_state(plant: &HalfPlant, x: &[f64; 8], zr: [f64; 2]) -> [f64; 8] {
    [
        x[0] - plant.a * x[1] - x[2],
        x[0] + plant.b * x[1] - x[3],
        x[2] - zr[0],
        x[3] - zr[1],
        x[4],
        x[5],
        x[6],
        x[7],
    ]
}
