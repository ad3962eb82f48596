//! Unilateral, frictional heel/toe contact of a standing foot (spec/06-feedback-and-simulation.md
//! §6.14): the sole is the foot link 3 from the heel (`heel` behind the ankle) to the toe
//! (`toe` ahead), the ground y = 0 with Coulomb friction μ. Each standing foot is in one
//! [`FootMode`]: flat and sticking (the three constraints of §6.7, today's fixed foot), flat
//! and sliding, pivoting on one point (sticking or sliding), or open. A mode is a set of
//! constraint rows a_kᵀ C_i ÿ = …, each with its force direction C_iᵀ e_k (e_k ≠ a_k only for
//! the normal row of a sliding contact, which carries the friction force −σμF_n); its
//! admissibility is checked by `guards` and the complementarity conditions of
//! `admissible`; the impact law is `impact`. Generic over [`Real`].

use super::plant::{
    applied_force, foot_constraints_from, plastic_impact, respond, Response, Support,
};
use crate::linalg::{Lu, Singular};
use crate::model::{mass_matrix, mass_matrix_from, Trig};
use crate::model::{Coords, Leg, Model, Reaction, Torques, N};
use crate::scalar::Real;
use nalgebra::{SMatrix, Vector3};
use serde::Serialize;

pub use super::plant::{FootMode, Point};

/// The sole and the ground of the unilateral plant, in the scalar.
#[derive(Clone, Debug, PartialEq)]
pub struct Sole<S: Real> {
    /// Ankle to heel, m.
    pub heel: S,
    /// Ankle to toe, m.
    pub toe: S,
    /// Coulomb friction coefficient.
    pub mu: S,
}

impl<S: Real> Sole<S> {
    /// The point's offset d along the sole from the ankle: `toe` or −`heel`.
    pub fn offset(&self, p: Point) -> S {
        match p {
            Point::Heel => -self.heel.clone(),
            Point::Toe => self.toe.clone(),
        }
    }
    /// The normal forces (heel, toe) of a flat foot with ankle wrench [F_x, F_y, M]
    /// (M = d F_y about the ankle): F_toe = (M + heel F_y)/(heel + toe),
    /// F_heel = F_y − F_toe. Unique (spec/06 §6.14: the redundancy of a flat foot).
    pub fn split(&self, w: &Reaction<S>) -> [S; 2] {
        let len = self.heel.clone() + self.toe.clone();
        let toe = (w[2].clone() + self.heel.clone() * w[1].clone()) / len;
        [w[1].clone() - toe.clone(), toe]
    }
}

/// Spatial tolerance of contact, 10⁻⁶ m (spec/06 §6.14): a point within 1 µm of the ground
/// counts as on it (300× the Baumgarte-held drift of a closed constraint, 3·10⁻⁹ m), and an
/// open point closes (an impact) when it is 1 µm below. Exact in every precision.
pub fn gap_tol<S: Real>() -> S {
    S::one() / S::from_int(1_000_000)
}
/// Velocity tolerance, 10⁻⁵ m/s (spec/06 §6.14): a point slower than 10 µm/s relative to the
/// ground is at rest (the drift of C_i ẏ is 7·10⁻⁸ m/s).
pub fn vel_tol<S: Real>() -> S {
    S::one() / S::from_int(100_000)
}
/// Shortest sole the unilateral plant accepts, m (spec/06 §6.14): 1000 × [`gap_tol`], so that
/// the gap tolerance is a tilt of at most 10⁻³ rad.
pub const MIN_SOLE: &str = "0.001";

/// A contact point's kinematics at (y, ẏ).
#[derive(Clone, Debug)]
pub(crate) struct PointKin<S: Real> {
    /// Position x, gap y (height above the ground).
    pub(crate) x: S,
    pub(crate) gap: S,
    /// Velocities.
    pub(crate) vx: S,
    pub(crate) vgap: S,
    /// The rows a_x, a_y with Ṗ = a C_i ẏ, and the velocity products q_x, q_y with
    /// P̈ = a (C_i ÿ + c_i0) + q.
    pub(crate) ax: Vector3<S>,
    pub(crate) ay: Vector3<S>,
    pub(crate) qx: S,
    pub(crate) qy: S,
}

impl<S: Real> PointKin<S> {
    /// Whether the point is on the ground (spec/06 §6.14): within 2 ε_g of it, twice the
    /// tolerance because the gap guard fires at gap = −ε_g, so the state after an event is up
    /// to ε_g below.
    pub(crate) fn on_ground(&self) -> bool {
        self.gap.abs() <= gap_tol::<S>() * S::from_int(2)
    }
}

/// One standing foot's kinematics: its ankle Jacobian C_i, c_i0, the ankle and foot angle,
/// and both points.
#[derive(Clone, Debug)]
pub(crate) struct FootKin<S: Real> {
    pub(crate) c: SMatrix<S, 3, N>,
    pub(crate) c0: Vector3<S>,
    ankle_x: S,
    ankle_y: S,
    vel: Vector3<S>,
    tilt: S,
    pub(crate) points: [PointKin<S>; 2],
}

impl<S: Real> FootKin<S> {
    /// The foot's angle from flat, θ_3 − π/2, rad.
    pub(crate) fn tilt(&self) -> &S {
        &self.tilt
    }
}

/// The kinematics of every standing foot of `support` (`None` for a swinging foot).
pub(crate) fn kinematics<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    trig: &Trig<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> [Option<FootKin<S>>; 2] {
    let fixed = foot_constraints_from(model, support, trig, y, yd);
    Leg::BOTH.map(|leg| {
        let fc = fixed[leg.index()].as_ref()?;
        let fp = support.feet[leg.index()].as_ref()?;
        let (s3, c3) = trig.angle(leg, 2).clone();
        // The ankle from §6.7's residuals φ = [A_x − x_fp, A_y, θ_3 − π/2].
        let ax = fc.phi[0].clone() + fp.clone();
        let ay = fc.phi[1].clone();
        let (c, c0) = (fc.c.clone(), fc.c0.clone());
        let v = c.clone() * yd.clone();
        let w2 = yd[leg.angles()[2]].sq();
        let points = Point::BOTH.map(|p| {
            let d = sole.offset(p);
            let rx = Vector3::new(S::one(), S::zero(), d.clone() * c3.clone());
            let ry = Vector3::new(S::zero(), S::one(), d.clone() * s3.clone());
            PointKin {
                x: ax.clone() + d.clone() * s3.clone(),
                gap: ay.clone() - d.clone() * c3.clone(),
                vx: rx.dot(&v),
                vgap: ry.dot(&v),
                qx: -(d.clone() * s3.clone() * w2.clone()),
                qy: d * c3.clone() * w2.clone(),
                ax: rx,
                ay: ry,
            }
        });
        Some(FootKin {
            vel: v,
            c,
            c0,
            ankle_x: ax,
            ankle_y: ay,
            tilt: fc.phi[2].clone(),
            points,
        })
    })
}

/// One constraint row of a mode: a_kᵀ C_i ÿ + a_kᵀ c_i0 + q_k = (Baumgarte) on its position
/// residual φ_k, with the force C_iᵀ e_k λ_k (e_k: the ankle wrench per unit λ_k).
#[derive(Clone, Debug)]
struct ContactRow<S: Real> {
    leg: usize,
    a: Vector3<S>,
    e: Vector3<S>,
    q: S,
    phi: S,
}

/// The rows of foot `leg` in `mode` (at most three), appended to `rows`.
fn rows_of<S: Real>(
    sole: &Sole<S>,
    leg: usize,
    mode: &FootMode<S>,
    footprint: &S,
    k: &FootKin<S>,
    rows: &mut [Option<ContactRow<S>>; 6],
    n: &mut usize,
) {
    let unit = |i: usize| {
        let mut v = Vector3::<S>::zeros();
        v[i] = S::one();
        v
    };
    let mut push = |r: ContactRow<S>| {
        rows[*n] = Some(r);
        *n += 1;
    };
    let mu = &sole.mu;
    match mode {
        FootMode::Flat => {
            let phi = [
                k.ankle_x.clone() - footprint.clone(),
                k.ankle_y.clone(),
                k.tilt.clone(),
            ];
            for (i, phi) in phi.into_iter().enumerate() {
                push(ContactRow {
                    leg,
                    a: unit(i),
                    e: unit(i),
                    q: S::zero(),
                    phi,
                });
            }
        }
        FootMode::FlatSlide { sigma, .. } => {
            let f = -(S::from_int(i32::from(*sigma)) * mu.clone());
            push(ContactRow {
                leg,
                a: unit(1),
                e: Vector3::new(f, S::one(), S::zero()),
                q: S::zero(),
                phi: k.ankle_y.clone(),
            });
            push(ContactRow {
                leg,
                a: unit(2),
                e: unit(2),
                q: S::zero(),
                phi: k.tilt.clone(),
            });
        }
        FootMode::Pivot { point, x } => {
            let pk = &k.points[point.index()];
            push(ContactRow {
                leg,
                a: pk.ax.clone(),
                e: pk.ax.clone(),
                q: pk.qx.clone(),
                phi: pk.x.clone() - x.clone(),
            });
            push(ContactRow {
                leg,
                a: pk.ay.clone(),
                e: pk.ay.clone(),
                q: pk.qy.clone(),
                phi: pk.gap.clone(),
            });
        }
        FootMode::PivotSlide { point, sigma, .. } => {
            let pk = &k.points[point.index()];
            let f = -(S::from_int(i32::from(*sigma)) * mu.clone());
            push(ContactRow {
                leg,
                a: pk.ay.clone(),
                e: pk.ay.clone() + pk.ax.clone() * f,
                q: pk.qy.clone(),
                phi: pk.gap.clone(),
            });
        }
        FootMode::Open => {}
    }
}

/// The rows of every standing foot of `support`.
fn all_rows<S: Real>(
    sole: &Sole<S>,
    support: &Support<S>,
    kin: &[Option<FootKin<S>>; 2],
) -> ([Option<ContactRow<S>>; 6], usize) {
    let mut rows: [Option<ContactRow<S>>; 6] = Default::default();
    let mut n = 0;
    for leg in Leg::BOTH {
        let i = leg.index();
        if let (Some(fp), Some(k)) = (&support.feet[i], &kin[i]) {
            rows_of(sole, i, &support.modes[i], fp, k, &mut rows, &mut n);
        }
    }
    (rows, n)
}

/// Solves [M −W; J 0] x = b for the rows (D = 9 + rows): column 0 of `top` with the rows'
/// right-hand sides −(a c_0 + q) − 2α a C ẏ − α² φ (`alpha` = None: an impact, right-hand side
/// 0), the other columns directions with 0 below.
fn solve_rows<S: Real, const D: usize, const R: usize>(
    mass: &SMatrix<S, N, N>,
    top: &SMatrix<S, N, R>,
    rows: &[Option<ContactRow<S>>; 6],
    kin: &[Option<FootKin<S>>; 2],
    alpha: Option<&S>,
) -> Result<SMatrix<S, D, R>, Singular> {
    let mut a = SMatrix::<S, D, D>::zeros();
    let mut b = SMatrix::<S, D, R>::zeros();
    a.fixed_view_mut::<N, N>(0, 0).copy_from(mass);
    b.fixed_view_mut::<N, R>(0, 0).copy_from(top);
    for (j, r) in rows.iter().flatten().enumerate() {
        let k = kin[r.leg].as_ref().expect("a standing foot's kinematics");
        let jrow = k.c.transpose() * r.a.clone();
        let w = k.c.transpose() * r.e.clone();
        for col in 0..N {
            a[(col, N + j)] = -w[col].clone();
            a[(N + j, col)] = jrow[col].clone();
        }
        if let Some(alpha) = alpha {
            let v = r.a.dot(&k.vel);
            b[(N + j, 0)] = -(r.a.dot(&k.c0) + r.q.clone())
                - S::from_int(2) * alpha.clone() * v
                - alpha.sq() * r.phi.clone();
        }
    }
    Ok(Lu::new(a)?.solve(&b))
}

/// The solution of [`solve_rows`] for any number of rows: ÿ (or ẏ⁺) and the multipliers,
/// folded into the ankle wrench of each leg Σ e_k λ_k, per column.
fn solve_any<S: Real, const R: usize>(
    mass: &SMatrix<S, N, N>,
    top: &SMatrix<S, N, R>,
    rows: &[Option<ContactRow<S>>; 6],
    n: usize,
    kin: &[Option<FootKin<S>>; 2],
    alpha: Option<&S>,
) -> Result<(SMatrix<S, N, R>, [SMatrix<S, 3, R>; 2]), Singular> {
    macro_rules! go {
        ($d:literal) => {{
            let x = solve_rows::<S, $d, R>(mass, top, rows, kin, alpha)?;
            let mut w = [SMatrix::<S, 3, R>::zeros(), SMatrix::<S, 3, R>::zeros()];
            for (j, r) in rows.iter().flatten().enumerate() {
                let lam = x.fixed_view::<1, R>(N + j, 0).into_owned();
                w[r.leg] += r.e.clone() * lam;
            }
            (x.fixed_view::<N, R>(0, 0).into_owned(), w)
        }};
    }
    Ok(match n {
        0 => go!(9),
        1 => go!(10),
        2 => go!(11),
        3 => go!(12),
        4 => go!(13),
        5 => go!(14),
        _ => go!(15),
    })
}

/// The plant's [`Response`] under unilateral contact (spec/06 §6.14): with every standing
/// foot flat and sticking exactly [`respond`] (the bilateral plant, to the bit); otherwise
/// the rows of each foot's mode, the reactions reported as the ankle wrench [F_x, F_y, M]
/// (M about the ankle) so that the controller and the rows read them as before.
#[allow(clippy::too_many_arguments)]
pub fn respond_contact<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    f_ext: &Coords<S>,
    alpha: &S,
    tau: &Torques<S>,
    dirs: Option<&SMatrix<S, 6, 3>>,
) -> Result<Response<S, 3>, Singular> {
    if support.all_flat() {
        return respond(model, support, y, yd, f_ext, alpha, tau, dirs);
    }
    let trig = Trig::new(y);
    let (force, b_t) = applied_force(model, &trig, yd, f_ext, tau);
    let mass = mass_matrix_from(model, &trig);
    let kin = kinematics(model, sole, support, &trig, y, yd);
    let (rows, n) = all_rows(sole, support, &kin);
    let mut out = Response::<S, 3>::zeros();
    match dirs {
        Some(g) => {
            let mut top = SMatrix::<S, N, 4>::zeros();
            top.set_column(0, &force);
            top.fixed_view_mut::<N, 3>(0, 1)
                .copy_from(&(b_t * g.clone()));
            let (x, w) = solve_any(&mass, &top, &rows, n, &kin, Some(alpha))?;
            out.ydd = x.fixed_view::<N, 1>(0, 0).into_owned();
            out.ydd_dirs = x.fixed_view::<N, 3>(0, 1).into_owned();
            for (i, wi) in w.iter().enumerate() {
                out.lambda[i] = wi.fixed_view::<3, 1>(0, 0).into_owned();
                out.lambda_dirs[i] = wi.fixed_view::<3, 3>(0, 1).into_owned();
            }
        }
        None => {
            let (x, w) = solve_any(&mass, &force, &rows, n, &kin, Some(alpha))?;
            out.ydd = x;
            out.lambda = w;
        }
    }
    for r in rows.iter().flatten() {
        let d = &mut out.drift[r.leg];
        let k = kin[r.leg].as_ref().expect("a standing foot's kinematics");
        // The residuals of the rows, in their own slots (flat: x, y, θ; pivot: x, y).
        let slot = if r.a == Vector3::new(S::zero(), S::zero(), S::one()) {
            2
        } else if r.a[1] != S::zero() && r.a[0] == S::zero() {
            1
        } else {
            0
        };
        d.0[slot] = r.phi.clone();
        d.1[slot] = r.a.dot(&k.vel);
    }
    Ok(out)
}

/// A quantity that must stay ≥ 0 while a foot keeps its mode (spec/06 §6.14): its sign
/// change inside a step is an event, located by bisection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guard {
    /// The normal force of a closed point (flat: the heel/toe split of F_y and M).
    Force(Point),
    /// μ F_n − |F_t| of a sticking foot.
    Friction,
    /// σ · slip velocity of a sliding foot (reaching 0: it may stick).
    Slip,
    /// The gap of an open point + [`gap_tol`] (reaching 0: it lands, an impact).
    Gap(Point),
}

/// The guards of a standing foot in `mode` with ankle wrench `w` (at most three).
pub(crate) fn guards<S: Real>(
    sole: &Sole<S>,
    mode: &FootMode<S>,
    k: &FootKin<S>,
    w: &Reaction<S>,
) -> [Option<(Guard, S)>; 3] {
    let friction = || sole.mu.clone() * w[1].clone() - w[0].abs();
    let gap = |p: Point| k.points[p.index()].gap.clone() + gap_tol::<S>();
    let sig = |s: &i8| S::from_int(i32::from(*s));
    match mode {
        FootMode::Flat => {
            let [h, t] = sole.split(w);
            [
                Some((Guard::Force(Point::Heel), h)),
                Some((Guard::Force(Point::Toe), t)),
                Some((Guard::Friction, friction())),
            ]
        }
        FootMode::FlatSlide { sigma, .. } => {
            let [h, t] = sole.split(w);
            [
                Some((Guard::Force(Point::Heel), h)),
                Some((Guard::Force(Point::Toe), t)),
                Some((Guard::Slip, sig(sigma) * k.vel[0].clone())),
            ]
        }
        FootMode::Pivot { point, .. } => [
            Some((Guard::Force(*point), w[1].clone())),
            Some((Guard::Friction, friction())),
            Some((Guard::Gap(point.other()), gap(point.other()))),
        ],
        FootMode::PivotSlide { point, sigma, .. } => [
            Some((Guard::Force(*point), w[1].clone())),
            Some((Guard::Slip, sig(sigma) * k.points[point.index()].vx.clone())),
            Some((Guard::Gap(point.other()), gap(point.other()))),
        ],
        FootMode::Open => [
            Some((Guard::Gap(Point::Heel), gap(Point::Heel))),
            Some((Guard::Gap(Point::Toe), gap(Point::Toe))),
            None,
        ],
    }
}

/// The first guard of any standing foot that is negative: the foot and the guard.
pub(crate) fn violated<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    reactions: &[Reaction<S>; 2],
) -> Option<(Leg, Guard)> {
    let kin = kinematics(model, sole, support, &Trig::new(y), y, yd);
    for leg in Leg::BOTH {
        let i = leg.index();
        let Some(k) = &kin[i] else { continue };
        for (g, v) in guards(sole, &support.modes[i], k, &reactions[i])
            .iter()
            .flatten()
        {
            if *v < S::zero() {
                return Some((leg, *g));
            }
        }
    }
    None
}

/// The candidate modes of a foot whose points `near` (heel, toe) are on the ground; in a
/// continuous mode (`resting`) the slip velocity decides the slide direction once the foot
/// moves (and excludes sticking), in an impact every direction is a candidate.
fn candidates<S: Real>(k: &FootKin<S>, near: [bool; 2], resting: bool, out: &mut Vec<FootMode<S>>) {
    let vt = vel_tol::<S>();
    let dirs = |v: &S| -> Vec<(bool, i8)> {
        // (stick allowed, slide direction) pairs; an impact may stop a slip, so every pair.
        if !resting || v.abs() <= vt {
            vec![(true, 0), (false, 1), (false, -1)]
        } else if *v > S::zero() {
            vec![(false, 1)]
        } else {
            vec![(false, -1)]
        }
    };
    if near[0] && near[1] {
        for (stick, s) in dirs(&k.vel[0]) {
            out.push(if stick {
                FootMode::Flat
            } else {
                FootMode::FlatSlide {
                    sigma: s,
                    from: k.ankle_x.clone(),
                }
            });
        }
    }
    for p in Point::BOTH {
        if !near[p.index()] {
            continue;
        }
        let pk = &k.points[p.index()];
        for (stick, s) in dirs(&pk.vx) {
            out.push(if stick {
                FootMode::Pivot {
                    point: p,
                    x: pk.x.clone(),
                }
            } else {
                FootMode::PivotSlide {
                    point: p,
                    sigma: s,
                    from: pk.x.clone(),
                }
            });
        }
    }
    out.push(FootMode::Open);
}

/// The candidate supports at a state (spec/06 §6.14): every combination of the standing
/// feet's candidate modes, the points counted on the ground when within [`gap_tol`] of it
/// and (`resting`: continuous modes) not separating faster than [`vel_tol`]. A mode already
/// in force keeps its anchor (footprint, pivot x, slide start).
pub(crate) fn candidate_supports<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    resting: bool,
) -> Vec<Support<S>> {
    let kin = kinematics(model, sole, support, &Trig::new(y), y, yd);
    let vt = vel_tol::<S>();
    let mut per_leg: [Vec<FootMode<S>>; 2] = [Vec::new(), Vec::new()];
    for leg in Leg::BOTH {
        let i = leg.index();
        let Some(k) = &kin[i] else {
            per_leg[i].push(FootMode::Open);
            continue;
        };
        // A point the mode in force holds closed is on the ground (its velocity residual is
        // the Baumgarte-held drift, large when the foot spins fast).
        let held = support.modes[i].closed();
        let near = Point::BOTH.map(|p| {
            let pk = &k.points[p.index()];
            pk.on_ground() && (held[p.index()] || !resting || pk.vgap.abs() <= vt)
        });
        let mut c = Vec::new();
        candidates(k, near, resting, &mut c);
        // Keep the anchor of the mode in force.
        for m in &mut c {
            let cur = &support.modes[i];
            let same = match (m.clone(), cur) {
                (FootMode::Pivot { point: a, .. }, FootMode::Pivot { point: b, .. }) => a == *b,
                (FootMode::FlatSlide { sigma: a, .. }, FootMode::FlatSlide { sigma: b, .. }) => {
                    a == *b
                }
                (
                    FootMode::PivotSlide {
                        point: a, sigma: s, ..
                    },
                    FootMode::PivotSlide {
                        point: b, sigma: t, ..
                    },
                ) => a == *b && s == *t,
                _ => false,
            };
            if same {
                *m = cur.clone();
            }
        }
        per_leg[i] = c;
    }
    let mut out = Vec::new();
    for m0 in &per_leg[0] {
        for m1 in &per_leg[1] {
            let mut s = support.clone();
            s.modes = [m0.clone(), m1.clone()];
            for leg in Leg::BOTH {
                let i = leg.index();
                if let (Some(fp), Some(k)) = (&mut s.feet[i], &kin[i]) {
                    // A foot that becomes flat from another mode is fixed where it is.
                    if s.modes[i] == FootMode::Flat && support.modes[i] != FootMode::Flat {
                        *fp = k.ankle_x.clone();
                    }
                }
            }
            out.push(s);
        }
    }
    out
}

/// Whether `cand` is admissible at the state with the loop's ÿ and ankle wrenches `w`
/// (spec/06 §6.14): every guard of every foot ≥ 0 — the slip guard, at the onset of a slide
/// (|v| ≤ [`vel_tol`]), replaced by the slip acceleration having the slide's sign — and every
/// point on the ground that the mode leaves open accelerating away from it (gap
/// acceleration ≥ 0: normal force ≥ 0 ⟂ gap acceleration ≥ 0).
pub(crate) fn admissible<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    cand: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    ydd: &Coords<S>,
    w: &[Reaction<S>; 2],
) -> bool {
    let kin = kinematics(model, sole, cand, &Trig::new(y), y, yd);
    let vt = vel_tol::<S>();
    for leg in Leg::BOTH {
        let i = leg.index();
        let Some(k) = &kin[i] else { continue };
        let mode = &cand.modes[i];
        let acc = k.c.clone() * ydd.clone() + k.c0.clone();
        let point_acc = |p: Point| {
            let pk = &k.points[p.index()];
            (
                pk.ax.dot(&acc) + pk.qx.clone(),
                pk.ay.dot(&acc) + pk.qy.clone(),
            )
        };
        for (g, v) in guards(sole, mode, k, &w[i]).iter().flatten() {
            let ok = match g {
                // A point on the ground is not held by its gap guard, which locates events
                // during a step, but by the complementarity below.
                Guard::Gap(p) if k.points[p.index()].on_ground() => true,
                Guard::Slip => {
                    let slip = match mode {
                        FootMode::PivotSlide { point, .. } => k.points[point.index()].vx.clone(),
                        _ => k.vel[0].clone(),
                    };
                    if slip.abs() <= vt {
                        let a = match mode {
                            FootMode::PivotSlide { point, .. } => point_acc(*point).0,
                            _ => acc[0].clone(),
                        };
                        S::from_int(i32::from(mode.sigma().unwrap_or(1))) * a >= S::zero()
                    } else {
                        *v >= S::zero()
                    }
                }
                _ => *v >= S::zero(),
            };
            if !ok {
                return false;
            }
        }
        let closed = mode.closed();
        for p in Point::BOTH {
            let pk = &k.points[p.index()];
            if closed[p.index()] || !pk.on_ground() || pk.vgap > vt {
                continue;
            }
            if pk.vgap < -vt.clone() || point_acc(p).1 < S::zero() {
                return false;
            }
        }
    }
    true
}

/// An impact (spec/06 §6.14): the post-impact velocity ẏ⁺ and the ankle-wrench impulses
/// Λ_i of `post` (its closed points get zero normal velocity — plastic —, sticking points
/// also zero tangential velocity, sliding ones the impulse −σμΛ_n), from
/// M (ẏ⁺ − ẏ⁻) = Σ C_iᵀ e_k Λ_k. With every standing foot flat and sticking it is
/// [`plastic_impact`] (§6.10) itself.
pub(crate) fn impact<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    post: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> Result<(Coords<S>, [Reaction<S>; 2]), Singular> {
    if post.all_flat() {
        return plastic_impact(model, post, y, yd);
    }
    let mass = mass_matrix(model, y);
    let kin = kinematics(model, sole, post, &Trig::new(y), y, yd);
    let (rows, n) = all_rows(sole, post, &kin);
    let top = mass.clone() * yd.clone();
    let (x, w) = solve_any(&mass, &top, &rows, n, &kin, None)?;
    Ok((x, w))
}

/// Whether the impact into `post` with the outcome (ẏ⁺, Λ) is admissible (spec/06 §6.14):
/// the normal impulse of every closed point ≥ 0 (a flat foot's split of Λ_y, Λ_M), a
/// sticking foot's |Λ_t| ≤ μΛ_n, a sliding foot's post-impact slip along σ, and every point
/// on the ground the mode leaves open not approaching it afterwards.
pub(crate) fn impact_admissible<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    post: &Support<S>,
    y: &Coords<S>,
    yd_plus: &Coords<S>,
    imp: &[Reaction<S>; 2],
    persistent: bool,
) -> bool {
    let kin = kinematics(model, sole, post, &Trig::new(y), y, yd_plus);
    let vt = vel_tol::<S>();
    // The persistent contacts' impulses are "≥ 0" within −m ε_v (m the biped's mass, M's x_H
    // entry): opening a point instead changes no velocity by more than the velocity tolerance,
    // so it is the same outcome (§6.14). Every other candidate: ≥ 0 exactly.
    let zero = if persistent {
        -(mass_matrix(model, y)[(0, 0)].clone() * vt.clone())
    } else {
        S::zero()
    };
    for leg in Leg::BOTH {
        let i = leg.index();
        let Some(k) = &kin[i] else { continue };
        let w = &imp[i];
        let friction = sole.mu.clone() * w[1].clone() - w[0].abs() >= zero;
        let ok = match &post.modes[i] {
            FootMode::Flat => {
                let [h, t] = sole.split(w);
                h >= zero && t >= zero && friction
            }
            FootMode::FlatSlide { sigma, .. } => {
                let [h, t] = sole.split(w);
                h >= zero
                    && t >= zero
                    && S::from_int(i32::from(*sigma)) * k.vel[0].clone() >= -vt.clone()
            }
            FootMode::Pivot { .. } => w[1] >= zero && friction,
            FootMode::PivotSlide { point, sigma, .. } => {
                w[1] >= zero
                    && S::from_int(i32::from(*sigma)) * k.points[point.index()].vx.clone()
                        >= -vt.clone()
            }
            FootMode::Open => true,
        };
        if !ok {
            return false;
        }
        let closed = post.modes[i].closed();
        for p in Point::BOTH {
            let pk = &k.points[p.index()];
            if !closed[p.index()] && pk.on_ground() && pk.vgap < -vt.clone() {
                return false;
            }
        }
    }
    true
}

/// A contact event of the unilateral plant (spec/06 §6.14): a foot changed its mode, with
/// the impulse and the kinetic energy lost when it was an impact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactEvent {
    /// Walk time, s.
    pub t: f64,
    /// The leg.
    pub leg: &'static str,
    /// What happened: `heel lifts`, `toe lifts`, `lifts`, `slips`, `sticks`, `lands`,
    /// `lifts off` (planned), `touches down` (planned).
    pub event: String,
    /// The mode before (`flat`, `on its toe`, `sliding flat (+x)`, `open`, …).
    pub from: String,
    /// The mode after.
    pub to: String,
    /// Part of the program (the nominal lift-off, a flat touchdown), not an unplanned event.
    pub planned: bool,
    /// The impact's impulse on the foot [Λ_x N·s, Λ_y N·s, Λ_M N·m·s], when it was one.
    pub impulse: Option<[f64; 3]>,
    /// The kinetic energy the impact took, J (≥ 0), when it was one.
    pub energy_lost: Option<f64>,
    /// How far the foot slid, m, when a slide ended.
    pub slid: Option<f64>,
}

/// What a change of foot mode `from` → `to` is called.
pub(crate) fn event_name<S: Real>(from: &FootMode<S>, to: &FootMode<S>) -> String {
    let (fc, tc) = (from.closed(), to.closed());
    let slid = from.sigma().is_some() && to.sigma().is_none();
    let slips = from.sigma().is_none() && to.sigma().is_some();
    let lifted: Vec<&str> = Point::BOTH
        .iter()
        .filter(|p| fc[p.index()] && !tc[p.index()])
        .map(|p| p.name())
        .collect();
    let landed: Vec<&str> = Point::BOTH
        .iter()
        .filter(|p| !fc[p.index()] && tc[p.index()])
        .map(|p| p.name())
        .collect();
    let mut parts = Vec::new();
    if lifted.len() == 2 {
        parts.push("lifts".to_string());
    } else if let Some(p) = lifted.first() {
        parts.push(format!("{p} lifts"));
    }
    if !landed.is_empty() {
        parts.push(format!("{} lands", landed.join(" and ")));
    }
    if slips {
        parts.push("slips".into());
    }
    if slid && tc != [false, false] {
        parts.push("sticks".into());
    }
    if parts.is_empty() {
        parts.push("changes mode".into());
    }
    parts.join(", ")
}

/// How far a sliding mode has slid at the state (the ankle or the pivot point against the
/// slide's start), m.
pub(crate) fn slide_distance<S: Real>(mode: &FootMode<S>, k: &FootKin<S>) -> Option<f64> {
    match mode {
        FootMode::FlatSlide { from, .. } => Some((k.ankle_x.clone() - from.clone()).to_f64()),
        FootMode::PivotSlide { point, from, .. } => {
            Some((k.points[point.index()].x.clone() - from.clone()).to_f64())
        }
        _ => None,
    }
}

/// Kinetic energy ½ ẏᵀ M ẏ.
pub(crate) fn kinetic_energy<S: Real>(model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> S {
    (mass_matrix(model, y) * yd.clone()).dot(yd) / S::from_int(2)
}

/// The impact into the unique admissible post-impact support (spec/06 §6.14). `landing`: the
/// foot of a scheduled touchdown (§6.10), placed flat (its mode `Flat` in `support`).
/// 1. The persistent contacts: every foot keeps its mode, a foot with approaching points
///    lands on them (flat when both are on the ground), sticking; when that impact is
///    admissible it is the one (with every foot flat: §6.10's impact, the bilateral plant's).
/// 2. No point on the ground approaching (normal velocity ≥ −[`vel_tol`]): no impact, zero
///    impulse; the landing foot is left open for the acceleration-level selection.
/// 3. Every candidate support in which only held or approaching points close, each impact
///    solved and checked by [`impact_admissible`]; those whose ẏ⁺ agree to [`vel_tol`] are
///    one outcome. None, or outcomes that differ: the message lists them (a computation
///    failure, never a guess).
#[allow(clippy::type_complexity)]
pub(crate) fn select_landing<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    landing: Option<Leg>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> Result<(Support<S>, Coords<S>, [Reaction<S>; 2]), String> {
    let kin = kinematics(model, sole, support, &Trig::new(y), y, yd);
    let vt = vel_tol::<S>();
    let mut base = support.clone();
    if let Some(w) = landing {
        base.modes[w.index()] = FootMode::Open;
    }
    let mut preferred = support.clone();
    let mut approaching = false;
    for leg in Leg::BOTH {
        let i = leg.index();
        let Some(k) = &kin[i] else { continue };
        let near = k.points.clone().map(|pk| pk.on_ground());
        let comes = Point::BOTH.map(|p| near[p.index()] && k.points[p.index()].vgap < -vt.clone());
        approaching |= comes.iter().any(|c| *c);
        let closed = base.modes[i].closed();
        if landing == Some(leg)
            || !Point::BOTH
                .iter()
                .any(|p| !closed[p.index()] && comes[p.index()])
        {
            continue;
        }
        preferred.modes[i] = if near == [true, true] {
            FootMode::Flat
        } else {
            let p = if near[0] { Point::Heel } else { Point::Toe };
            FootMode::Pivot {
                point: p,
                x: k.points[p.index()].x.clone(),
            }
        };
        if support.modes[i] != FootMode::Flat && preferred.modes[i] == FootMode::Flat {
            preferred.feet[i] = Some(k.ankle_x.clone());
        }
    }
    if let Ok((yd_plus, imp)) = impact(model, sole, &preferred, y, yd) {
        if impact_admissible(model, sole, &preferred, y, &yd_plus, &imp, true) {
            return Ok((preferred, yd_plus, imp));
        }
    }
    if !approaching {
        // No impact; a landing foot at rest (every point slower than ε_v) stays as placed,
        // flat and sticking, one moving away is left open.
        let zero = Reaction::<S>::zeros();
        let mut post = base;
        if let Some(w) = landing {
            let rest = kin[w.index()].as_ref().is_some_and(|k| {
                k.points
                    .iter()
                    .all(|pk| pk.vgap.abs() <= vt && pk.vx.abs() <= vt)
            });
            if rest {
                post.modes[w.index()] = FootMode::Flat;
            }
        }
        return Ok((post, yd.clone(), [zero.clone(), zero]));
    }
    let mut fits = Vec::new();
    let mut tried = 0;
    for cand in candidate_supports(model, sole, &base, y, yd, false) {
        tried += 1;
        if let Ok((yd_plus, imp)) = impact(model, sole, &cand, y, yd) {
            if impact_admissible(model, sole, &cand, y, &yd_plus, &imp, false) {
                fits.push((cand, yd_plus, imp));
            }
        }
    }
    let velocities: Vec<&Coords<S>> = fits.iter().map(|f| &f.1).collect();
    let mass = mass_matrix(model, y);
    if let Some(best) = one_outcome_within(fits.iter().map(|f| &f.0), &velocities, &mass, &vt) {
        return Ok(fits.swap_remove(best));
    }
    Err(format!(
        "{} of {tried} candidate impacts are admissible{}",
        fits.len(),
        describe_fits(fits.iter().map(|f| &f.0))
    ))
}

/// Whether a point of a standing foot that `support` leaves open is on the ground (within
/// 2 [`gap_tol`]) and approaches it faster than [`vel_tol`]: an impact is due (§6.14).
pub(crate) fn approaching<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> bool {
    let kin = kinematics(model, sole, support, &Trig::new(y), y, yd);
    let vt = vel_tol::<S>();
    Leg::BOTH.iter().any(|l| {
        let closed = support.modes[l.index()].closed();
        kin[l.index()].as_ref().is_some_and(|k| {
            Point::BOTH.iter().any(|p| {
                let pk = &k.points[p.index()];
                !closed[p.index()] && pk.on_ground() && pk.vgap < -vt.clone()
            })
        })
    })
}

/// An impact at a point's landing (no scheduled touchdown): [`select_landing`] with no
/// landing foot.
#[allow(clippy::type_complexity)]
pub(crate) fn select_impact<S: Real>(
    model: &Model<S>,
    sole: &Sole<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> Result<(Support<S>, Coords<S>, [Reaction<S>; 2]), String> {
    select_landing(model, sole, support, None, y, yd)
}

/// The modes of the supports that fit, for a message.
pub(crate) fn describe_fits<'a, S: Real + 'a>(
    fits: impl Iterator<Item = &'a Support<S>>,
) -> String {
    let list: Vec<String> = fits
        .map(|s| {
            let m: Vec<String> = Leg::BOTH
                .iter()
                .filter(|l| s.feet[l.index()].is_some())
                .map(|l| format!("{} {}", l.name(), s.modes[l.index()].describe()))
                .collect();
            m.join(" + ")
        })
        .collect();
    if list.is_empty() {
        String::new()
    } else {
        format!(": {}", list.join("; "))
    }
}

/// The time tolerance of the event locator (spec/06 §6.14), s: bisection in exact rationals
/// until the bracket is below 2⁻⁴⁰ s ≈ 9.1·10⁻¹³ s in f64 (the guards' roundoff, ~10⁻¹³ of
/// their scale, allows no finer sign), 2⁻⁵⁰ s ≈ 8.9·10⁻¹⁶ s at more than 53 bits.
pub fn event_tolerance(bits: u32) -> rug::Rational {
    let e = if bits <= 53 { 40 } else { 50 };
    rug::Rational::from((rug::Integer::from(1), rug::Integer::from(1) << e))
}

/// How many points a support keeps closed, sticking ones counted twice: the label chosen
/// among candidates with one outcome.
fn closure<S: Real>(s: &Support<S>) -> usize {
    Leg::BOTH
        .iter()
        .filter(|l| s.feet[l.index()].is_some())
        .map(|l| {
            let m = &s.modes[l.index()];
            let closed = m.closed().iter().filter(|c| **c).count();
            2 * closed + usize::from(closed > 0 && m.sigma().is_none())
        })
        .sum()
}

/// The candidate to take when every admissible one has the same outcome (spec/06 §6.14):
/// the velocities (or accelerations) `out` of the candidates that fit agree to 10⁻⁶ of
/// their size — a degenerate complementarity (a point with zero force and zero relative
/// motion is both closed and open) — and the label is the one keeping the most points
/// closed and sticking. `None` when nothing fits or the outcomes differ.
pub(crate) fn one_outcome<'a, S: Real + 'a>(
    fits: impl Iterator<Item = &'a Support<S>>,
    out: &[&Coords<S>],
) -> Option<usize> {
    let fits: Vec<&Support<S>> = fits.collect();
    let first = out.first()?;
    let scale = first
        .iter()
        .fold(S::one(), |m, v| if v.abs() > m { v.abs() } else { m });
    let tol = scale / S::from_int(1_000_000);
    let agree = out.iter().all(|o| {
        o.iter()
            .zip(first.iter())
            .all(|(a, b)| (a.clone() - b.clone()).abs() <= tol)
    });
    if !agree {
        return None;
    }
    (0..fits.len()).max_by_key(|&i| closure(fits[i]))
}

/// [`one_outcome`] with the outcomes compared in the kinetic-energy metric (spec/06 §6.14):
/// the velocities (or accelerations) `out` agree when every difference d from the first has
/// dᵀ M d ≤ m v², m the biped's mass (M's x_H entry) — the difference moves no more than the
/// whole biped moving at `v` would ([`vel_tol`] for ẏ⁺, [`vel_tol`]/h for ÿ).
pub(crate) fn one_outcome_within<'a, S: Real + 'a>(
    fits: impl Iterator<Item = &'a Support<S>>,
    out: &[&Coords<S>],
    mass: &SMatrix<S, N, N>,
    v: &S,
) -> Option<usize> {
    let fits: Vec<&Support<S>> = fits.collect();
    let first = out.first()?;
    let bound = mass[(0, 0)].clone() * v.sq();
    let agree = out.iter().all(|o| {
        let d = (*o).clone() - (*first).clone();
        (mass * d.clone()).dot(&d) <= bound
    });
    if !agree {
        return None;
    }
    (0..fits.len()).max_by_key(|&i| closure(fits[i]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback::Controller;
    use crate::reference::{with_precision, Mp};
    use crate::simulation::setup::{plant_model, Setup};
    use crate::walk::WalkPlan;

    /// Every impact of a sticking mode loses energy, and exactly the kinetic energy of the
    /// velocity it removes: T⁻ − T⁺ = ½ Δẏᵀ M Δẏ (Carnot; ẏ⁺ᵀ M Δẏ = (J ẏ⁺)ᵀ Λ = 0), for the
    /// flat foot (the bilateral impact) and a foot on its toe or heel, standing alone and with
    /// the other foot flat.
    fn carnot<S: Real>(tol: f64) {
        let setup = Setup::default();
        let plan = WalkPlan::<S>::new(&setup.model, &setup.gait).unwrap();
        let model = plant_model(&setup).to_model::<S>();
        let tab = (Controller::new(&plan).tables(0, &(S::from_int(3) / S::from_int(10)))).unwrap();
        let y = tab.motion.y.clone();
        // A velocity with every component (the landing foot moving into the ground).
        let yd = Coords::<S>::from_fn(|i, _| S::from_int(i as i32 - 4) / S::from_int(7));
        let sole = Sole {
            heel: S::from_int(1) / S::from_int(20),
            toe: S::from_int(3) / S::from_int(20),
            mu: S::from_int(4) / S::from_int(5),
        };
        let standing = plan.programs[0].standing;
        let fp = plan.programs[0].ankles[standing.index()].clone();
        let modes = [
            FootMode::Flat,
            FootMode::Pivot {
                point: Point::Toe,
                x: S::zero(),
            },
            FootMode::Pivot {
                point: Point::Heel,
                x: S::zero(),
            },
        ];
        for both in [false, true] {
            for m in &modes {
                let mut support = Support::single(standing, fp.clone());
                support.modes[standing.index()] = m.clone();
                if both {
                    let o = standing.other().index();
                    support.feet[o] = Some(S::zero());
                }
                let (yd_plus, _) = impact(&model, &sole, &support, &y, &yd).unwrap();
                let lost = kinetic_energy(&model, &y, &yd) - kinetic_energy(&model, &y, &yd_plus);
                let dv = yd.clone() - yd_plus.clone();
                let carnot = kinetic_energy(&model, &y, &dv);
                let before = kinetic_energy(&model, &y, &yd).to_f64();
                assert!(lost.to_f64() > 0.0, "{} gains energy", m.describe());
                let err = (lost - carnot).abs().to_f64() / before;
                assert!(err < tol, "{}: {err:e}", m.describe());
            }
        }
    }

    /// 10⁻¹⁰ of T⁻ in f64: the 15×15 impact solve's κ ≤ 10⁴ times ε with margin.
    #[test]
    fn impacts_lose_the_energy_of_the_velocity_they_remove_f64() {
        carnot::<f64>(1e-10);
    }

    /// 10⁻⁶⁰ at 256 bits: the same bound with ε = 10⁻⁷⁷.
    #[test]
    fn impacts_lose_the_energy_of_the_velocity_they_remove_256_bits() {
        with_precision(256, || carnot::<Mp>(1e-60));
    }

    /// The flat foot's normal forces are the unique split of F_y and M: F_heel + F_toe = F_y
    /// and toe·F_toe − heel·F_heel = M (the moment about the ankle), exactly for these
    /// binary fractions.
    #[test]
    fn the_flat_split_reproduces_the_wrench() {
        let sole = Sole {
            heel: 0.25,
            toe: 0.5,
            mu: 1.0,
        };
        let w = Reaction::<f64>::new(3.0, 12.0, 1.5);
        let [h, t] = sole.split(&w);
        assert_eq!(h + t, 12.0);
        assert_eq!(0.5 * t - 0.25 * h, 1.5);
    }
}
