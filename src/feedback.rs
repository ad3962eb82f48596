//! The feedback half of the paper's motion/force control (Sec. 3, Eqs. 10–13): the gain
//! matrices G_p, G_f along the nominal walk, the program-constraint violations φ*, φ̇* of a
//! measured state, and the correction Δτ (spec/06-feedback-and-simulation.md §6.1–§6.4).
//!
//! Everything is generic over [`Real`]; the tables are evaluated with the *controller's*
//! model (the [`WalkPlan`]'s), which may differ from the plant's.

use crate::force_program::zmp_blend;
use crate::inverse_dynamics::{nominal_torques, whole_body_wrench, WalkErrorCause};
use crate::linalg::{Lu, Singular};
use crate::model::{
    ankle, forces, forces_from, input_matrix, mass_matrix, mass_matrix_from, Coords, Leg, Model,
    Reaction, Torques, K, N, TH_T, X_H, Y_H,
};
use crate::program::{
    complement, complement_from, constraint_jacobian, constraint_residual, leg_rows,
    nominal_motion, program_accelerations, program_targets, program_velocities, velocity_products,
    NominalMotion, PhaseKind, ProgramTargets, ROWS_A,
};
use crate::scalar::{dec, Decimal, Real};
use crate::walk::WalkPlan;
use nalgebra::{SMatrix, SVector};
use rug::Rational;

/// How the force loop reads λ_b (spec/06 §6.5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Measurement {
    /// λ_b measured at the same instant as the torque it produces: the algebraic loop
    /// λ_b = λ_b(τ(λ_b)) is solved exactly (it is affine in τ). The default.
    #[default]
    Exact,
    /// λ_b from the previous control sample (one integrator step earlier).
    Delayed,
}

impl Measurement {
    /// `exact` or `delayed` (the config-file spelling).
    pub fn name(self) -> &'static str {
        match self {
            Measurement::Exact => "exact",
            Measurement::Delayed => "delayed",
        }
    }
    /// Parses the config-file spelling.
    pub fn parse(text: &str) -> Option<Measurement> {
        match text {
            "exact" => Some(Measurement::Exact),
            "delayed" => Some(Measurement::Delayed),
            _ => None,
        }
    }
}

/// What the force loop of Eq. (11) holds the managed (trailing) foot's reaction λ_b at in
/// double support (`[feedback] force_target`, spec/06 §6.16).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ForceTarget {
    /// λ_bn(t) of the force program (Eq. 11 as printed). The default.
    #[default]
    Program,
    /// The ZMP distributor: the blend's share of the whole-body wrench that the commanded
    /// motion ÿ* of Eq. (10) needs at the measured state, λ_b* = (1 − α) W_b(y_s, ẏ_s, ÿ*) +
    /// α(1 − α) δ F_y* e_M (only with `force_program = "zmp-blend"`).
    Wrench,
}

impl ForceTarget {
    /// Every target, in the order of its spellings.
    pub const ALL: [ForceTarget; 2] = [ForceTarget::Program, ForceTarget::Wrench];

    /// The spelling in the file.
    pub fn name(self) -> &'static str {
        match self {
            ForceTarget::Program => "program",
            ForceTarget::Wrench => "wrench",
        }
    }
}

/// The feedback gains as exact decimals (spec/06 §6.6): one ω with K_p = ω², K_c = 2ω
/// (critically damped program errors), the force gains K_f, K_f0 of Eq. (11) (scalar
/// multiples of I₃), and the force measurement's delay in control samples (0: exact, the
/// algebraic loop solved; 1: one sample late) — a number, like every key of the config file.
#[derive(Clone, Debug, PartialEq)]
pub struct GainSpec {
    /// ω, 1/s: bandwidth of the program-error dynamics φ̈* + 2ω φ̇* + ω² φ* = 0.
    pub omega: Decimal,
    /// K_f (dimensionless): proportional force gain.
    pub k_f: Decimal,
    /// K_f0, 1/s: integral force gain.
    pub k_f0: Decimal,
    /// 0 ([`Measurement::Exact`]) or 1 ([`Measurement::Delayed`]).
    pub force_delay: Decimal,
    /// What the force loop holds λ_b at (spec/06 §6.16).
    pub force_target: ForceTarget,
}

impl Default for GainSpec {
    /// ω = 20 /s, K_f = 0.5, K_f0 = 30 /s, exact measurement (justified in spec/06 §6.6).
    fn default() -> Self {
        GainSpec {
            omega: dec("20"),
            k_f: dec("0.5"),
            k_f0: dec("30"),
            force_delay: dec("0"),
            force_target: ForceTarget::Program,
        }
    }
}

/// RK4's stability limit on the negative real axis: |R(−x)| ≤ 1 exactly for 0 ≤ x ≤ this,
/// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 (the real root of x³ − 4x² + 12x − 24 = 0; spec/06 §6.6).
pub const RK4_REAL_LIMIT: f64 = 2.785_293_563_405_281;

/// Names a key where it was set, with its value (`my.toml:4: K_f = -0.99`, `K_f = 0.5 (default)`).
pub type Describe<'a> = &'a dyn Fn(&str, &Decimal) -> String;

/// A message about the integrator's largest step with a gap where the caller says where the
/// step comes from (`step 0.004 s, dt 0.01 s`, or the flags that set them): `before`, the
/// source, `after`.
#[derive(Clone, Debug, PartialEq)]
pub struct AroundStep {
    /// The text before the step's source.
    pub before: String,
    /// The text after it.
    pub after: String,
}

impl GainSpec {
    /// The relation of K_f to the measurement (spec/06 §6.6): K_f > −1 with the exact loop,
    /// |K_f| < 1 with the delayed one; a message when it does not hold. The keys' own ranges
    /// (ω ≥ 0, K_f0 ≥ 0, `force_delay` ∈ {0, 1}) are the parameter table's
    /// (`config/table.rs`).
    pub fn problems(&self, describe: Describe<'_>) -> Vec<String> {
        let mut out = Vec::new();
        let delay = self.force_delay.rational();
        let kf = self.k_f.rational();
        // With a force_delay that is neither 0 nor 1, K_f is held to the exact loop's (the
        // weaker) condition: one message per mistake.
        let delay_ok = *delay == 0 || *delay == 1;
        match if delay_ok {
            self.measurement()
        } else {
            Measurement::Exact
        } {
            Measurement::Exact if *kf <= -1 => out.push(format!(
                "{}: must be > -1 (the exact force loop divides by 1 + K_f)",
                describe("K_f", &self.k_f)
            )),
            Measurement::Delayed if *kf <= -1 || *kf >= 1 => out.push(format!(
                "{}: must satisfy |K_f| < 1 with a delayed measurement",
                describe("K_f", &self.k_f)
            )),
            _ => {}
        }
        out
    }

    /// The conditions that involve the integrator's largest step `h` (spec/06 §6.6), exactly:
    /// ω h ≤ 1 (the program errors' double eigenvalue −ω inside RK4's region with margin) and
    /// the force integral's rate times h within RK4's real-axis limit — the rate is
    /// K_f0/(1 + K_f) with the exact loop ((1 + K_f) e + K_f0 ∫e = e_ff, §6.4), so
    /// K_f0 h ≤ [`RK4_REAL_LIMIT`]·(1 + K_f); K_f0 h ≤ 1 with the delayed loop (§6.5). `step`
    /// Each message leaves a gap for where h comes from (the caller names the step and the
    /// output interval, [`AroundStep`]). Assumes [`GainSpec::problems`] found nothing.
    pub fn step_problems(&self, h: &Rational, describe: Describe<'_>) -> Vec<AroundStep> {
        let mut out = Vec::new();
        let hf = f64::from_rational(h);
        if Rational::from(self.omega.rational() * h) > 1 {
            out.push(AroundStep {
                before: format!(
                    "{}: too fast for the integrator's largest step h = {hf:.6} s (",
                    describe("omega", &self.omega)
                ),
                after: format!(
                    "): need omega·h ≤ 1 (omega·h = {:.4})",
                    self.omega.to_f64() * hf
                ),
            });
        }
        let kf0_h = Rational::from(self.k_f0.rational() * h);
        match self.measurement() {
            Measurement::Exact => {
                let one_kf = Rational::from(self.k_f.rational() + 1u32);
                let limit = Rational::from_f64(RK4_REAL_LIMIT).expect("finite") * &one_kf;
                if kf0_h > limit {
                    out.push(AroundStep {
                        before: format!(
                            "{} with {}: the force integral's rate K_f0/(1 + K_f) = {:.6} /s \
                             times the integrator's largest step h = {hf:.6} s (",
                            describe("K_f0", &self.k_f0),
                            describe("K_f", &self.k_f),
                            f64::from_rational(&Rational::from(self.k_f0.rational() / &one_kf)),
                        ),
                        after: format!(
                            ") is {:.4}, beyond RK4's stability limit {RK4_REAL_LIMIT:.4}: \
                             raise K_f, lower K_f0 or the step",
                            f64::from_rational(&Rational::from(&kf0_h / &one_kf)),
                        ),
                    });
                }
            }
            Measurement::Delayed => {
                if kf0_h > 1 {
                    out.push(AroundStep {
                        before: format!(
                            "{}: too fast for the integrator's largest step h = {hf:.6} s (",
                            describe("K_f0", &self.k_f0),
                        ),
                        after: format!(
                            ") with a delayed measurement: need K_f0·h ≤ 1 (K_f0·h = {:.4})",
                            f64::from_rational(&kf0_h)
                        ),
                    });
                }
            }
        }
        out
    }

    /// The gains in the scalar type.
    pub fn to_gains<S: Real>(&self) -> Gains<S> {
        let w = S::from_decimal(&self.omega);
        Gains {
            k_p: w.sq(),
            k_c: S::from_int(2) * w,
            k_f: S::from_decimal(&self.k_f),
            k_f0: S::from_decimal(&self.k_f0),
            measurement: self.measurement(),
            force_target: self.force_target,
        }
    }

    /// The measurement mode `force_delay` selects (anything but 0 counts as delayed;
    /// [`GainSpec::problems`] admits only 0 and 1).
    pub fn measurement(&self) -> Measurement {
        if *self.force_delay.rational() == 0 {
            Measurement::Exact
        } else {
            Measurement::Delayed
        }
    }

    /// The gains for `measurement`, the others unchanged.
    pub fn with_measurement(self, measurement: Measurement) -> Self {
        GainSpec {
            force_delay: dec(match measurement {
                Measurement::Exact => "0",
                Measurement::Delayed => "1",
            }),
            ..self
        }
    }
}

/// The gains in the scalar type: K_p = ω² I, K_c = 2ω I, K_f I₃, K_f0 I₃.
#[derive(Clone, Debug)]
pub struct Gains<S: Real> {
    /// Position gain K_p, Eq. (10).
    pub k_p: S,
    /// Velocity gain K_c, Eq. (10).
    pub k_c: S,
    /// Force gain K_f, Eq. (11).
    pub k_f: S,
    /// Integral force gain K_f0, Eq. (11).
    pub k_f0: S,
    /// How λ_b is measured (exact loop or delayed).
    pub measurement: Measurement,
    /// What the force loop holds λ_b at (spec/06 §6.16).
    pub force_target: ForceTarget,
}

/// What the controller stores for one instant of the nominal walk (spec/06 §6.2): the
/// nominal state and control (Eqs. 8, 9, 6, 19) and the gain matrices (Eqs. 12, 13).
#[derive(Clone, Debug)]
pub struct Tables<S: Real> {
    /// Single or double support.
    pub kind: PhaseKind,
    /// The standing leg.
    pub standing: Leg,
    /// The program (a), (b) at this instant (for φ* of a measured state).
    pub targets: ProgramTargets<S>,
    /// y_n, ẏ_n, ÿ_n, C(y_n), c0 of the nominal walk.
    pub motion: NominalMotion<S>,
    /// τ_n (Eq. 9).
    pub tau_n: Torques<S>,
    /// λ_bn (Eq. 19) in DS, zero in SS.
    pub lambda_bn: Reaction<S>,
    /// G_p = (D_c Bᵀ)⁻¹ D_c M C⁻¹ (Eq. 12), k×n (erratum N2).
    pub g_p: SMatrix<S, K, N>,
    /// G_f = (D_c Bᵀ)⁻¹ D_c C_bᵀ (Eq. 13), k×m in every phase (erratum N2).
    pub g_f: SMatrix<S, K, 3>,
    /// The ZMP blend's α(s) and δ(s) at this instant (spec/03 §3.13): in double support under
    /// `force_program = "zmp-blend"`, else `None`.
    pub blend: Option<(S, S)>,
}

/// The controller's nominal walk with the constant (D_c Bᵀ)⁻¹ of each standing leg
/// (spec/03 §3.4: D_c Bᵀ does not depend on y), from which [`Controller::tables`] forms
/// G_p and G_f by products.
#[derive(Clone, Debug)]
pub struct Controller<'a, S: Real> {
    /// The nominal walk the feedback acts on.
    pub plan: &'a WalkPlan<S>,
    inv_dbt: [SMatrix<S, K, K>; 2],
}

impl<'a, S: Real> Controller<'a, S> {
    /// Precomputes (D_c Bᵀ)⁻¹ for both standing legs (unimodular: never singular).
    pub fn new(plan: &'a WalkPlan<S>) -> Self {
        Controller {
            plan,
            inv_dbt: dbt_inverses(plan),
        }
    }

    /// The controller of `plan` with (D_c Bᵀ)⁻¹ of both legs already formed by
    /// [`dbt_inverses`] of the same plan (a controller that owns its plan keeps them).
    pub fn with_inverses(plan: &'a WalkPlan<S>, inv_dbt: &[SMatrix<S, K, K>; 2]) -> Self {
        Controller {
            plan,
            inv_dbt: inv_dbt.clone(),
        }
    }

    /// The tables at `t_local` into phase `phase` (Eqs. 8, 9, 12, 13, 19; spec/06 §6.2), all
    /// evaluated on the nominal state (y_n, ẏ_n) of the controller's model. τ_n is computed by
    /// the same function and inputs as the nominal walk's (`inverse_dynamics::evaluate`), so it is the
    /// walk's τ_n to the last bit.
    pub fn tables(&self, phase: usize, t_local: &S) -> Result<Tables<S>, WalkErrorCause> {
        let plan = self.plan;
        let prog = &plan.programs[phase];
        let model = &plan.model;
        let targets = program_targets(prog, t_local);
        let motion = nominal_motion(model, &targets).map_err(WalkErrorCause::Kinematics)?;
        let standing = prog.standing;
        let managed = standing.other();
        let mass = mass_matrix_from(model, &motion.trig);
        let h = forces_from(model, &motion.trig, &motion.yd);
        let d_c = complement_from(model, &motion.trig, standing);
        let singular = |what| move |_: Singular| WalkErrorCause::Singular(what);
        let lambda_bn = plan.managed(phase).reaction(t_local, &prog.duration, || {
            let c_c = leg_rows(&motion.c, standing);
            let c_c0 = motion
                .c0
                .fixed_rows::<3>(3 + 3 * standing.index())
                .into_owned();
            let lu = Lu::new(mass.clone()).map_err(singular("M"))?;
            whole_body_wrench(standing, &d_c, &mass, &lu, &h, &motion.ydd, &c_c, &c_c0)
                .map_err(singular("C_c M⁻¹ C_cᵀ"))
        })?;
        let c_b = leg_rows(&motion.c, managed);
        let managed_force: SVector<S, N> = c_b.transpose() * lambda_bn.clone();
        let tau_n = nominal_torques(standing, &d_c, &mass, &h, &motion.ydd, &managed_force);
        let inv = &self.inv_dbt[standing.index()];
        // G_p = (D_c Bᵀ)⁻¹ (D_c M) C⁻¹, with (D_c M) C⁻¹ = (C⁻ᵀ (D_c M)ᵀ)ᵀ: one 6-column solve.
        let dm = d_c.clone() * mass;
        let x = Lu::new(motion.c.transpose())
            .map_err(singular("C"))?
            .solve(&dm.transpose());
        let g_p = inv.clone() * x.transpose();
        let g_f = inv.clone() * (d_c * c_b.transpose());
        let blend = plan.blend[phase]
            .as_ref()
            .map(|b| b.at(t_local, &prog.duration));
        Ok(Tables {
            kind: prog.kind,
            standing,
            targets,
            motion,
            tau_n,
            lambda_bn,
            g_p,
            g_f,
            blend,
        })
    }
}

/// (D_c Bᵀ)⁻¹ of the standing legs R and L (spec/03 §3.4: constant, unimodular).
pub fn dbt_inverses<S: Real>(plan: &WalkPlan<S>) -> [SMatrix<S, K, K>; 2] {
    let b_t = input_matrix::<S>().transpose();
    let y0 = Coords::<S>::zeros();
    let inv = |leg: Leg| {
        Lu::new(complement(&plan.model, &y0, leg) * b_t.clone())
            .expect("D_c Bᵀ is unimodular (spec/03 §3.4)")
            .inverse()
    };
    [inv(Leg::R), inv(Leg::L)]
}

/// [`Controller::tables`] for a one-off instant.
pub fn tables<S: Real>(
    plan: &WalkPlan<S>,
    phase: usize,
    t_local: &S,
) -> Result<Tables<S>, WalkErrorCause> {
    Controller::new(plan).tables(phase, t_local)
}

/// The rows of φ that are motion program constraints in a phase (spec/06 §6.3): (a) always,
/// (b1) of the swing leg in SS; never (c), never (b2).
pub fn program_rows(kind: PhaseKind, standing: Leg) -> [bool; N] {
    let mut rows = [false; N];
    for r in rows.iter_mut().take(ROWS_A) {
        *r = true;
    }
    if kind == PhaseKind::Single {
        let r0 = ROWS_A + 3 * standing.other().index();
        for r in rows.iter_mut().skip(r0).take(3) {
            *r = true;
        }
    }
    rows
}

/// φ* and φ̇* of a measured state (y_s, ẏ_s) (spec/06 §6.3): φ(y_s, t) of Eqs. (14), (15)
/// and φ̇ = C(y_s) ẏ_s + ∂φ/∂t, with the rows that are not motion program constraints set
/// to zero. Uses the controller's kinematic parameters.
pub fn program_errors<S: Real>(
    plan: &WalkPlan<S>,
    tables: &Tables<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> (SVector<S, N>, SVector<S, N>) {
    let model = &plan.model;
    let p = &tables.targets;
    let phi = constraint_residual(model, y, p);
    // ∂φ/∂t = −(program velocities); subtracting their exact zeros leaves the other rows as they are.
    let dphi = constraint_jacobian(model, y) * yd.clone() - program_velocities(p);
    let rows = program_rows(tables.kind, tables.standing);
    let mask = |v: SVector<S, N>| {
        SVector::<S, N>::from_fn(|i, _| if rows[i] { v[i].clone() } else { S::zero() })
    };
    (mask(phi), mask(dphi))
}

/// The motion part of Eq. (11): −G_p (K_c φ̇* + K_p φ*).
pub fn motion_correction<S: Real>(
    tables: &Tables<S>,
    gains: &Gains<S>,
    phi: &SVector<S, N>,
    dphi: &SVector<S, N>,
) -> Torques<S> {
    let v = dphi.clone() * gains.k_c.clone() + phi.clone() * gains.k_p.clone();
    -(tables.g_p.clone() * v)
}

/// The force part of Eq. (11), sign as derived in spec/06 §6.4 (the printed + is right):
/// G_f (K_f Δλ_b + K_f0 ∫Δλ_b dt). Zero in SS (no managed leg).
pub fn force_correction<S: Real>(
    tables: &Tables<S>,
    gains: &Gains<S>,
    delta_lambda: &Reaction<S>,
    integral: &Reaction<S>,
) -> Torques<S> {
    if tables.kind == PhaseKind::Single {
        return Torques::<S>::zeros();
    }
    let v = delta_lambda.clone() * gains.k_f.clone() + integral.clone() * gains.k_f0.clone();
    tables.g_f.clone() * v
}

/// Δτ of Eq. (11) in full: −G_p (K_c φ̇* + K_p φ*) + G_f (K_f Δλ_b + K_f0 ∫Δλ_b dt).
pub fn correction<S: Real>(
    tables: &Tables<S>,
    gains: &Gains<S>,
    phi: &SVector<S, N>,
    dphi: &SVector<S, N>,
    delta_lambda: &Reaction<S>,
    integral: &Reaction<S>,
) -> Torques<S> {
    motion_correction(tables, gains, phi, dphi)
        + force_correction(tables, gains, delta_lambda, integral)
}

/// ÿ* of Eq. (10) at a measured state (spec/06 §6.3, §6.16): C(y_s) ÿ* = −(c0(y_s, ẏ_s) + K_c φ̇* +
/// K_p φ*), c0 = Ċẏ + ∂²φ/∂t² with ∂²φ/∂t² = −(the program's accelerations) in the rows (a)
/// and the ankle rows; the rows that are not program rows hold φ̈ = 0. The controller's model.
pub fn target_acceleration<S: Real>(
    model: &Model<S>,
    tables: &Tables<S>,
    gains: &Gains<S>,
    (y, yd): (&Coords<S>, &Coords<S>),
    (phi, dphi): (&SVector<S, N>, &SVector<S, N>),
) -> Result<Coords<S>, Singular> {
    let rhs = -(velocity_products(model, y, yd)
        + dphi.clone() * gains.k_c.clone()
        + phi.clone() * gains.k_p.clone())
        + program_accelerations(&tables.targets);
    Ok(Lu::new(constraint_jacobian(model, y))?.solve(&rhs))
}

/// The whole-body ground wrench [F_x, F_y, M] at the ankle of `leg` that the motion (y, ẏ, ÿ)
/// needs (spec/03 §3.13): with r = M ÿ − h (= Cᵀλ, the joint torques do no work on a rigid
/// displacement), F_x = e_xᵀr, F_y = e_yᵀr and the moment about the origin Q = e_ωᵀr
/// (e_ω: δx_H = −y_H, δy_H = x_H, every leg angle +1, θ_T −1), moved to the ankle A:
/// M = Q − (A_x F_y − A_y F_x). Independent of τ and of how the feet share the load.
pub fn whole_body_wrench_at<S: Real>(
    model: &Model<S>,
    (y, yd, ydd): (&Coords<S>, &Coords<S>, &Coords<S>),
    leg: Leg,
) -> Reaction<S> {
    let r = mass_matrix(model, y) * ydd.clone() - forces(model, y, yd);
    let (fx, fy) = (r[X_H].clone(), r[Y_H].clone());
    let mut q = y[X_H].clone() * fy.clone() - y[Y_H].clone() * fx.clone() - r[TH_T].clone();
    for l in Leg::BOTH {
        for i in l.angles() {
            q += r[i].clone();
        }
    }
    let a = ankle(model, y, leg);
    let m = q - (a.x.clone() * fy.clone() - a.y.clone() * fx.clone());
    Reaction::<S>::new(fx, fy, m)
}

/// The force loop's target for λ_b at a measured state (spec/06 §6.16): λ_bn(t) (`program`),
/// or with `wrench` in double support under the ZMP blend λ_b* = (1 − α) W_b(y_s, ẏ_s, ÿ*) +
/// α(1 − α) δ F_y* e_M — W_b the whole-body wrench at the managed ankle that Eq. (10)'s
/// target acceleration ÿ* needs ([`target_acceleration`], [`whole_body_wrench_at`]), α, δ the
/// blend's (spec/03 §3.13). It depends on the state and the program, never on τ.
pub fn force_target<S: Real>(
    plan: &WalkPlan<S>,
    tables: &Tables<S>,
    gains: &Gains<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> Result<Reaction<S>, Singular> {
    let Some((alpha, delta)) = &tables.blend else {
        return Ok(tables.lambda_bn.clone());
    };
    if gains.force_target != ForceTarget::Wrench || tables.kind != PhaseKind::Double {
        return Ok(tables.lambda_bn.clone());
    }
    let model = &plan.model;
    let (phi, dphi) = program_errors(plan, tables, y, yd);
    let ydd = target_acceleration(model, tables, gains, (y, yd), (&phi, &dphi))?;
    let w_b = whole_body_wrench_at(model, (y, yd, &ydd), tables.standing.other());
    Ok(zmp_blend(&w_b, alpha, delta))
}
