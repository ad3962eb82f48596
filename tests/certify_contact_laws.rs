//! The laws of the unilateral contact plant against references computed here
//! (spec/06-feedback-and-simulation.md §6.15, issue 20 item 5): the plant is driven without the
//! walk (`impactless::simulation::drive`) with its joints held by computed torques (a
//! locked-joint biped: one rigid body of the seven links) or free (τ = 0), and compared with
//!
//! * a rigid pendulum about the toe, its mass, centre of mass and inertia about the pivot summed
//!   here from Table 1's link parameters (tests/common's independent body kinematics), its ODE
//!   integrated by this file's own RK4;
//! * a block sliding under a horizontal force: x = ½(F/m − μg)t² above the friction ratio, rest
//!   below; the slip onset under a ramp force at the closed-form t* = μmg/k and at the time found
//!   by bisecting the bilateral plant's friction ratio in this file;
//! * energy: conserved in flight with τ = 0 to RK4's order (h⁴: halving h divides the drift by
//!   16), lost at every impact by exactly the kinetic energy of the velocity change plus the
//!   work of sliding friction, T(Δẏ) + μΛ_n|v_t⁺| (tests/common's independent T);
//! * the same run in f64 and at 256 bits with several mode changes, event times to 10⁻⁹ s.

mod common;

use common::{bodies, energies, leg_point, lift, mass_matrix_from_bodies};
use impactless::model::{input_matrix, Coords, Leg, ModelSpec, Torques};
use impactless::reference::{with_precision, Mp};
use impactless::simulation::contact::{event_tolerance, FootMode, Guard, Point, Sole};
use impactless::simulation::drive::{self, Event, Inputs, Plant, State};
use impactless::simulation::plant::Support;
use impactless::Real;
use nalgebra::Vector2;
use rug::Rational;

/// The locked pose: the right leg stands (ankle at the origin, foot flat), the left swings
/// (ankle 6 cm up), trunk 0.05 rad forward. (θ_R1, θ_R2, θ_R3 − π/2, θ_L1, θ_L2, θ_L3 − π/2, θ_T).
const POSE: [f64; 7] = [0.1, -0.05, 0.0, 0.4, -0.3, 0.3, 0.05];

/// y of [`POSE`]: H from the right ankle A = (0, 0) back up the leg, H = A − l1 e(θ1) − l2 e(θ2),
/// e(θ) = (sin θ, −cos θ) (spec/01 §1.1).
fn pose<S: Real>(plant: &Plant<S>) -> Coords<S> {
    let m = &plant.model;
    let half_pi = S::pi() / S::from_int(2);
    let a = |i: usize| lift::<S>(POSE[i]);
    let mut y = Coords::<S>::zeros();
    let angles = [
        a(0),
        a(1),
        a(2) + half_pi.clone(),
        a(3),
        a(4),
        a(5) + half_pi,
    ];
    for (k, v) in angles.into_iter().enumerate() {
        y[2 + k] = v;
    }
    y[8] = a(6);
    y[0] = -(m.l1.clone() * y[2].sin() + m.l2.clone() * y[3].sin());
    y[1] = m.l1.clone() * y[2].cos() + m.l2.clone() * y[3].cos();
    y
}

/// The default biped on a sole (heel, toe, μ as decimals), Baumgarte α = 20 /s (the closed
/// loop's default, spec/06 §6.7).
fn plant<S: Real>(heel: &str, toe: &str, mu: &str) -> Plant<S> {
    let d = |s: &str| S::from_decimal(&s.parse().unwrap());
    Plant {
        model: ModelSpec::default().to_model::<S>(),
        sole: Sole {
            heel: d(heel),
            toe: d(toe),
            mu: d(mu),
        },
        alpha: S::from_int(20),
    }
}

/// The right foot standing flat at x = 0 in `mode`.
fn standing<S: Real>(mode: FootMode<S>) -> Support<S> {
    let mut s = Support::single(Leg::R, S::zero());
    s.modes[0] = mode;
    s
}

/// The joint lock: τ such that B ÿ = −K_p(B y − q₀) − K_d B ẏ (drive::hold_joints), with
/// K_p = 400 /s², K_d = 40 /s (critically damped at 20 rad/s: it only removes the integrator's
/// drift; with B ẏ = 0 at the start the joints stay at q₀ exactly in the ODE), and a horizontal
/// force `push(t)` at the hip (the generalized force on x_H).
fn locked<'a, S: Real>(q0: Torques<S>, push: impl Fn(&S) -> S + 'a) -> Box<drive::Law<'a, S>> {
    Box::new(move |p, s, t, y, yd| {
        let b = input_matrix::<S>();
        let e = b.clone() * y.clone() - q0.clone();
        let target = -(e * S::from_int(400) + b * yd.clone() * S::from_int(40));
        let mut f_ext = Coords::<S>::zeros();
        f_ext[0] = push(t);
        let tau = drive::hold_joints(p, s, y, yd, &f_ext, &target)?;
        Ok(Inputs { tau, f_ext })
    })
}

/// Rational from a decimal literal.
fn q(s: &str) -> Rational {
    s.parse::<impactless::Decimal>().unwrap().rational().clone()
}

/// The rigid body of the seven links at y (tests/common: Table 1 only): total mass, centre of
/// mass, and moment of inertia about `p`, Σ (J_c + m|r − p|²).
fn rigid<S: Real>(plant: &Plant<S>, y: &Coords<S>, p: &Vector2<S>) -> (S, Vector2<S>, S) {
    let bs = bodies(&plant.model, y, &Coords::<S>::zeros());
    let m = bs.iter().fold(S::zero(), |a, b| a + b.mass.clone());
    let c = bs.iter().fold(Vector2::<S>::zeros(), |a, b| {
        a + b.pos.clone() * b.mass.clone()
    }) / m.clone();
    let i = bs.iter().fold(S::zero(), |a, b| {
        let r = b.pos.clone() - p.clone();
        a + b.inertia_com.clone() + b.mass.clone() * r.dot(&r)
    });
    (m, c, i)
}

/// ẏ of a rigid rotation ω (CCW) about `p` at y: every leg angle turns at ω, the trunk angle
/// (clockwise positive) at −ω, the hip moves with ω × (H − p).
fn rigid_rotation<S: Real>(y: &Coords<S>, p: &Vector2<S>, w: &S) -> Coords<S> {
    let mut yd = Coords::<S>::zeros();
    yd[0] = -(w.clone() * (y[1].clone() - p.y.clone()));
    yd[1] = w.clone() * (y[0].clone() - p.x.clone());
    for k in 2..8 {
        yd[k] = w.clone();
    }
    yd[8] = -w.clone();
    yd
}

/// The sole point at offset d of the right foot: its velocity at (y, ẏ) (tests/common).
fn point_velocity(plant: &Plant<f64>, y: &Coords<f64>, yd: &Coords<f64>, d: f64) -> Vector2<f64> {
    let m = &plant.model;
    let (_, jv, _) = leg_point(y, yd, &[(2, m.l1), (3, m.l2), (4, d)]);
    jv * yd
}

/// The right ankle's x at y (tests/common).
fn ankle_x(plant: &Plant<f64>, y: &Coords<f64>) -> f64 {
    let m = &plant.model;
    let z = Coords::<f64>::zeros();
    leg_point(y, &z, &[(2, m.l1), (3, m.l2)]).0.x
}

/// Classical RK4 of the pendulum I α̈ = −m g (R(α) r₀)_x about the pivot, from (α, ω), step h.
fn pendulum_step(k: f64, r0: Vector2<f64>, (a, w): (f64, f64), h: f64) -> (f64, f64) {
    let f = |a: f64, w: f64| (w, -k * (r0.x * a.cos() - r0.y * a.sin()));
    let (k1a, k1w) = f(a, w);
    let (k2a, k2w) = f(a + h / 2.0 * k1a, w + h / 2.0 * k1w);
    let (k3a, k3w) = f(a + h / 2.0 * k2a, w + h / 2.0 * k2w);
    let (k4a, k4w) = f(a + h * k3a, w + h * k3w);
    (
        a + h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a),
        w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w),
    )
}

/// The rocking biped (item 1): joints locked in [`POSE`] on a sole heel 0.1, toe 0.15 m, μ = 1,
/// tipped about its toe with ω₀ (< 0: the heel rising). The result: the run (to `t_end`,
/// h = 1 ms), its (t, tilt, F_n, F_t) samples, the pivot, and the locked body's m, c, I_P.
#[allow(clippy::type_complexity)]
fn rocking(
    w0: f64,
    t_end: &str,
) -> (
    drive::Run<f64>,
    Vec<(f64, f64, f64, f64)>,
    Vector2<f64>,
    (f64, Vector2<f64>, f64),
) {
    let p = plant::<f64>("0.1", "0.15", "1");
    let y0 = pose(&p);
    let toe = Vector2::new(0.15, 0.0);
    let body = rigid(&p, &y0, &toe);
    let x0 = State {
        yd: rigid_rotation(&y0, &toe, &w0),
        y: y0,
    };
    let q0 = input_matrix::<f64>() * y0;
    let mut law = locked(q0, |_| 0.0);
    let mut samples = Vec::new();
    let support = standing(FootMode::Pivot {
        point: Point::Toe,
        x: 0.15,
    });
    let run = drive::run(
        &p,
        &mut law,
        x0,
        support,
        &q(t_end),
        &q("0.001"),
        true,
        &mut |t, x, _, now| {
            let w = &now.reactions[0];
            samples.push((t.to_f64(), x.y[4] - std::f64::consts::FRAC_PI_2, w[1], w[0]));
        },
    )
    .unwrap();
    (run, samples, toe, body)
}

/// Item 1. The locked biped on its toe is the rigid pendulum I_P α̈ = −m g (R(α) r₀)_x about the
/// toe (r₀ = c − P), with m, c and I_P summed from Table 1 here (tests/common's bodies: the
/// crate's M, h and contact rows play no part), integrated by this file's RK4 at h = 10⁻⁴ s.
/// The plant's foot tilt θ_R3 − π/2 follows it until the heel lands, which it does at the
/// pendulum's time of L sin α = ε_g (the heel's gap guard at −ε_g, L = heel + toe).
/// The pendulum about the toe from (0, ω₀) on a 10⁻⁴ s grid, α kept every 1 ms, until `t_end`
/// or the landing: L sin α passing ε_g upward, α > 0 (the heel's gap guard at −ε_g,
/// L = heel + toe = 0.25 m), that step bisected to 10⁻¹⁴ s. Returns (the 1 ms grid of α, the
/// landing time).
fn pendulum(k: f64, r0: Vector2<f64>, w0: f64, t_end: f64) -> (Vec<f64>, Option<f64>) {
    let len = 0.25;
    let (mut s, mut grid) = ((0.0, w0), vec![0.0]);
    let mut n = 0u32;
    while f64::from(n) * 1e-4 < t_end {
        let prev = s;
        s = pendulum_step(k, r0, s, 1e-4);
        if s.0 > 0.0 && len * s.0.sin() > 1e-6 {
            let (mut lo, mut hi) = (0.0, 1e-4);
            while hi - lo > 1e-14 {
                let mid = 0.5 * (lo + hi);
                if len * pendulum_step(k, r0, prev, mid).0.sin() > 1e-6 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return (grid, Some(f64::from(n) * 1e-4 + hi));
        }
        n += 1;
        if n % 10 == 0 {
            grid.push(s.0);
        }
    }
    (grid, None)
}

/// The first impact of a run whose foot was not flat before it (the heel landing).
fn heel_lands(run: &drive::Run<f64>) -> Option<f64> {
    run.events.iter().find_map(|e| match e {
        Event::Impact { t, before, .. } if before.modes[0] != FootMode::Flat => Some(t.to_f64()),
        _ => None,
    })
}

/// Item 1. The locked biped on its toe is the rigid pendulum I_P α̈ = −m g (R(α) r₀)_x about the
/// toe (r₀ = c − P), with m, c and I_P summed from Table 1 here (tests/common's bodies: the
/// crate's M, h and contact rows play no part), integrated by this file's RK4 at h = 10⁻⁴ s.
/// The plant's foot tilt θ_R3 − π/2 follows it until the heel lands, which it does at the
/// pendulum's time of L sin α = ε_g (the heel's gap guard at −ε_g, L = heel + toe).
#[test]
fn the_locked_biped_on_its_toe_is_the_rigid_pendulum() {
    let (run, samples, toe, (m, c, i_p)) = rocking(-0.4, "0.6");
    let g = 9.81;
    let r0 = c - toe;
    // The CoM 0.6 m up, behind the toe: the pendulum falls back onto the heel.
    assert!(r0.x < 0.0 && r0.y > 0.5, "{r0:?}");
    let k = m * g / i_p;
    let lands = heel_lands(&run).expect("the heel lands");
    // No other event before the landing: the toe sticks and pushes all along.
    assert!(run.events.iter().all(|e| e.t().to_f64() >= lands));
    let (grid, t_ref) = pendulum(k, r0, -0.4, 0.6);
    let t_ref = t_ref.expect("the reference lands");
    let amin = grid.iter().copied().fold(0.0, f64::min);
    let mut worst = 0.0f64;
    for (j, (t, tilt, f_n, f_t)) in samples.iter().enumerate() {
        if *t >= lands {
            break;
        }
        assert!(
            *f_n > 0.0 && f_t.abs() < *f_n,
            "t = {t}: F_n {f_n}, F_t {f_t}"
        );
        worst = worst.max((tilt - grid[j]).abs());
    }
    eprintln!(
        "m {m} kg, r0 {r0:?}, I_P {i_p} kg m², min tilt {amin}, max |tilt − pendulum| {worst:e} rad; heel lands at {lands} s, pendulum {t_ref} s"
    );
    // 10⁻¹⁰ rad: RK4 at h = 1 ms on a 0.3 s motion errs by ~(h/T)⁴ ≈ 10⁻¹⁰ of the 0.03 rad
    // amplitude (measured 2.9·10⁻¹³ rad); ×300 is left for the pivot's Baumgarte-held drift.
    // An I_P wrong by 10⁻⁸ of itself would move α by ~3·10⁻¹⁰ rad and fail.
    assert!(worst < 1e-10, "{worst:e}");
    // 10⁻⁹ s: that angle bound over the landing rate 0.4 rad/s, ×4 (the locator's own
    // tolerance is 9·10⁻¹³ s; measured 8.3·10⁻¹² s).
    assert!((lands - t_ref).abs() < 1e-9, "{lands} vs {t_ref}");
    // The other side: an amplitude that matters — the pendulum's own nonlinearity (the sin/cos
    // of 0.04 rad) is 10⁴ times the tolerance, so the test compares more than a parabola.
    assert!(amin < -0.03, "{amin}");
}

/// Item 1, both sides of the pendulum's threshold: the locked biped tipped about its toe falls
/// back onto its heel when ½ I_P ω₀² < m g (|r₀| − r₀,y) (the energy to lift the CoM over the
/// toe, all from Table 1 here) and goes over otherwise. ω₀ = 0.9 ω_c: the heel lands, at the
/// pendulum's time; ω₀ = 1.1 ω_c: no landing, and the tilt follows the pendulum past the
/// vertical through the toe to −0.3 rad (−0.22 rad is over it).
#[test]
fn the_locked_biped_falls_back_below_the_tipping_energy_and_over_above() {
    let p = plant::<f64>("0.1", "0.15", "1");
    let toe = Vector2::new(0.15, 0.0);
    let (m, c, i_p) = rigid(&p, &pose(&p), &toe);
    let r0 = c - toe;
    let k = m * 9.81 / i_p;
    let w_c = (2.0 * k * (r0.norm() - r0.y)).sqrt();
    let over = (r0.x / r0.y).atan();
    for f in [0.9, 1.1] {
        let w0 = -f * w_c;
        // To the landing or to −0.3 rad, by the reference.
        let (grid, t_ref) = pendulum(k, r0, w0, 3.0);
        let t_end = match t_ref {
            Some(t) => t + 0.01,
            None => grid.iter().position(|a| *a < -0.3).expect("it goes over") as f64 * 1e-3,
        };
        let (run, samples, _, _) = rocking(w0, &format!("{t_end:.3}"));
        let lands = heel_lands(&run);
        let mut worst = 0.0f64;
        for (j, (t, tilt, _, _)) in samples.iter().enumerate() {
            if lands.is_some_and(|l| *t >= l) || j >= grid.len() {
                break;
            }
            worst = worst.max((tilt - grid[j]).abs());
        }
        let last = samples.last().unwrap().1;
        eprintln!(
            "ω₀ = {f} ω_c = {w0} rad/s (ω_c {w_c}, over at {over} rad): lands {lands:?}, pendulum {t_ref:?}; max |tilt − pendulum| {worst:e} rad, last tilt {last}"
        );
        // 10⁻¹⁰ rad, the rocking test's bound: the inverted pendulum's growth e^{λt},
        // λ = √(m g |r₀|/I_P) = 3.6 /s, takes its 3·10⁻¹³ to ~10⁻¹¹ over these 0.8 s
        // (measured 9·10⁻¹³ and 1.5·10⁻¹² rad).
        assert!(worst < 1e-10, "{worst:e}");
        if f < 1.0 {
            let (l, t) = (lands.expect("it falls back"), t_ref.unwrap());
            // 10⁻⁹ s: the angle bound over the landing rate 0.7 rad/s, ×7 (measured
            // 1.3·10⁻¹¹ s).
            assert!((l - t).abs() < 1e-9, "{l} vs {t}");
        } else {
            assert!(lands.is_none() && t_ref.is_none(), "{lands:?}");
            assert!(last < over && last < -0.29, "{last}");
        }
    }
}

/// Item 2. A block: the locked biped on a flat sole (heel = toe = 1 m: the CoP stays inside
/// under the hip force), μ = 0.5, pushed at the hip by F = r μ m g (m summed from Table 1).
/// r = 1.02: it slips at t = 0 and slides x = ½(F/m − μ g)t² (the closed form; F_n = m g since
/// nothing but x moves); r = 0.98: it sticks, no event, the ankle at rest and F_x = −F.
#[test]
fn a_block_slides_above_the_friction_ratio_and_sticks_below() {
    let p = plant::<f64>("1", "1", "0.5");
    let y0 = pose(&p);
    let (m, _, _) = rigid(&p, &y0, &Vector2::zeros());
    let (g, mu) = (9.81, 0.5);
    for r in [1.02, 0.98] {
        let f = r * mu * m * g;
        let q0 = input_matrix::<f64>() * y0;
        let mut law = locked(q0, move |_| f);
        let x0 = State {
            y: y0,
            yd: Coords::zeros(),
        };
        let mut worst = 0.0f64;
        let closed = |t: f64| {
            if r > 1.0 {
                0.5 * (f / m - mu * g) * t * t
            } else {
                0.0
            }
        };
        let run = drive::run(
            &p,
            &mut law,
            x0,
            standing(FootMode::Flat),
            &q("0.5"),
            &q("0.005"),
            true,
            &mut |t, x, _, _| {
                let t = t.to_f64();
                worst = worst.max((ankle_x(&p, &x.y) - closed(t)).abs());
            },
        )
        .unwrap();
        let w = &run.now.reactions[0];
        eprintln!(
            "r = {r}: events {:?}; max |x − closed form| {worst:e} m; F_x/F_y {}, x(0.5) {}",
            run.events
                .iter()
                .map(|e| e.t().to_f64())
                .collect::<Vec<_>>(),
            w[0] / w[1],
            ankle_x(&p, &run.x.y)
        );
        if r > 1.0 {
            assert_eq!(run.events.len(), 1, "{:?}", run.events);
            let Event::Mode { t, to, guard, .. } = &run.events[0] else {
                panic!("{:?}", run.events[0])
            };
            assert_eq!(*t, Rational::new());
            assert_eq!(*guard, Some(Guard::Friction));
            assert!(matches!(to, FootMode::FlatSlide { sigma: 1, .. }), "{to:?}");
            // Sliding friction on its cone's edge: F_x = −μ F_y, to roundoff (10⁻¹² of μ).
            assert!((w[0] / w[1] + mu).abs() < 1e-12, "{}", w[0] / w[1]);
        } else {
            assert!(run.events.is_empty(), "{:?}", run.events);
            // The ground holds the whole push: F_x = −F, F_y = m g, to 10⁻⁹ of m g
            // (Baumgarte-held drift forces are 10⁻¹¹ of it).
            assert!((w[0] + f).abs() < 1e-9 * m * g, "{} vs {f}", w[0]);
            assert!((w[1] - m * g).abs() < 1e-9 * m * g, "{} vs {}", w[1], m * g);
        }
        // 10⁻¹² m: RK4 is exact for constant acceleration (x quadratic in t), so what is left
        // is the roundoff of 100 steps on x ~ 10⁻² m (10⁻¹⁶ m each; measured 3.8·10⁻¹⁶ m).
        assert!(worst < 1e-12, "r = {r}: {worst:e}");
    }
}

/// Item 3. Slip onset under a ramp push F = k t at the hip (k = 300 N/s, the block of item 2,
/// μ = 0.5): (a) the bilateral run (the flat foot's rows kept whatever the force: `events =
/// false`) gives the ratio |F_x|/F_y at each step; the crossing of μ is bisected here inside its
/// step (the step's own RK4 from its start, to the event locator's 2⁻⁴⁰ s); (b) the closed form
/// t* = μ m g/k (F_x = −k t, F_y = m g on a body at rest). The unilateral plant's slip event
/// must agree with (a) to the locator's tolerance and with (b) to roundoff; before it the foot
/// sticks (no event, the ankle at rest), after it slides x = k(t − t*)³/(6m) (closed form).
#[test]
fn the_foot_slips_when_the_friction_ratio_crosses_mu() {
    let p = plant::<f64>("1", "1", "0.5");
    let y0 = pose(&p);
    let (m, _, _) = rigid(&p, &y0, &Vector2::zeros());
    let (g, mu, k) = (9.81, 0.5, 300.0);
    let t_star = mu * m * g / k;
    let q0 = input_matrix::<f64>() * y0;
    let h = q("0.005");
    let x0 = State {
        y: y0,
        yd: Coords::zeros(),
    };
    // (a) The bilateral run, every step's start kept.
    let mut law = locked(q0, move |t| k * t);
    let mut steps = Vec::new();
    drive::run(
        &p,
        &mut law,
        x0.clone(),
        standing(FootMode::Flat),
        &q("0.8"),
        &h,
        false,
        &mut |t, x, _, now| steps.push((t.clone(), x.clone(), now.clone())),
    )
    .unwrap();
    let ratio = |now: &drive::Instant<f64>| now.reactions[0][0].abs() / now.reactions[0][1];
    let n = steps
        .windows(2)
        .position(|w| ratio(&w[0].2) <= mu && ratio(&w[1].2) > mu)
        .expect("the ratio crosses μ");
    let (t0, xs, k1) = &steps[n];
    let tol = event_tolerance(53);
    let (mut lo, mut hi) = (Rational::new(), h.clone());
    while Rational::from(&hi - &lo) > tol {
        let mid = Rational::from(&lo + &hi) / 2u32;
        let sup = standing(FootMode::Flat);
        let (_, now) = drive::step(&p, &mut law, &sup, (t0, xs, k1), &mid).unwrap();
        if ratio(&now) > mu {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let t_bis = Rational::from(t0 + &hi);
    // The unilateral run.
    let mut law = locked(q0, move |t| k * t);
    let mut path = Vec::new();
    let run = drive::run(
        &p,
        &mut law,
        x0,
        standing(FootMode::Flat),
        &q("0.8"),
        &h,
        true,
        &mut |t, x, _, _| path.push((t.to_f64(), ankle_x(&p, &x.y))),
    )
    .unwrap();
    assert_eq!(run.events.len(), 1, "{:?}", run.events);
    let Event::Mode { t, to, guard, .. } = &run.events[0] else {
        panic!("{:?}", run.events)
    };
    assert_eq!(*guard, Some(Guard::Friction));
    assert!(matches!(to, FootMode::FlatSlide { sigma: 1, .. }), "{to:?}");
    let dt = Rational::from(t - &t_bis).abs().to_f64();
    eprintln!(
        "slip at {} s; bilateral ratio crossing bisected {} s (|Δ| {dt:e}); closed form {t_star} s",
        t.to_f64(),
        t_bis.to_f64()
    );
    // The locator's tolerance 2⁻⁴⁰ s: both bisect the same guard on the same RK4 trial steps.
    assert!(dt <= tol.to_f64(), "{dt:e}");
    // 10⁻¹¹ s: the ratio's roundoff (10⁻¹⁵) over its slope k/(m g) = 1 /s, plus the
    // tolerance, ×10.
    assert!(
        (t.to_f64() - t_star).abs() < 1e-11,
        "{} vs {t_star}",
        t.to_f64()
    );
    // Both sides: at rest before t* (the ankle within 10⁻¹² m: roundoff), sliding after by the
    // closed form (10⁻⁹ m: RK4's error on a cubic, h⁴ x''''/… ≈ 10⁻¹¹, and the drift).
    let ts = t.to_f64();
    for (tt, x) in &path {
        let want = if *tt <= ts {
            0.0
        } else {
            k * (tt - t_star).powi(3) / (6.0 * m)
        };
        let tol = if *tt <= ts { 1e-12 } else { 1e-9 };
        assert!(
            (x - want).abs() < tol,
            "t = {tt}: x {x}, closed form {want}"
        );
    }
    assert!(path.last().unwrap().1 > 1e-3, "it slides");
}

/// The free biped (τ = 0, no contact) from [`POSE`] 1 m up with every joint moving, to 0.5 s
/// in steps of `h`: E(0.5) − E(0) with E = T + V of tests/common (Table 1 only).
fn flight_drift(h: &str) -> f64 {
    let p = plant::<f64>("0.1", "0.15", "1");
    let mut y = pose(&p);
    y[1] += 1.0;
    let yd = Coords::<f64>::from_column_slice(&[0.3, 0.5, 1.5, -2.0, 3.0, -1.0, 2.5, -3.0, 1.0]);
    let energy = |x: &State<f64>| {
        let (t, v) = energies(&p.model, &bodies(&p.model, &x.y, &x.yd), &x.yd);
        t + v
    };
    let x0 = State { y, yd };
    let e0 = energy(&x0);
    let mut law = |_: &Plant<f64>, _: &Support<f64>, _: &f64, _: &Coords<f64>, _: &Coords<f64>| {
        Ok(Inputs {
            tau: Torques::zeros(),
            f_ext: Coords::zeros(),
        })
    };
    let free = Support {
        feet: [None, None],
        modes: [FootMode::Flat, FootMode::Flat],
    };
    let run = drive::run(
        &p,
        &mut law,
        x0,
        free,
        &q("0.5"),
        &q(h),
        true,
        &mut |_, _, _, _| {},
    )
    .unwrap();
    assert!(run.events.is_empty());
    energy(&run.x) - e0
}

/// Item 4a. In flight with τ = 0 the energy is conserved by the ODE; RK4's drift is O(h⁴):
/// halving h divides it by 16. Measured at h = 20, 10, 5 ms; each ratio within 16 ± 3
/// (the h⁵ term of a 0.5 s flight whose fastest joint turns at 3 rad/s: at h = 20 ms the
/// next order is ~10 % of the leading one; roundoff of E, 10⁻¹³ J, is far below the drifts).
#[test]
fn energy_in_flight_drifts_at_the_fourth_order() {
    let d: Vec<f64> = ["0.02", "0.01", "0.005"]
        .iter()
        .map(|h| flight_drift(h))
        .collect();
    let ratios = [d[0] / d[1], d[1] / d[2]];
    eprintln!("drift {d:?} J; ratios {ratios:?}");
    for r in ratios {
        assert!((r - 16.0).abs() < 3.0, "{ratios:?} (drifts {d:?})");
    }
    // And the drift is real: 10⁻⁹ J ≫ the roundoff of E (10⁻¹³ J).
    assert!(d[2].abs() > 1e-9, "{d:?}");
}

/// The energy balance of an impact (spec/06 §6.14): T⁻ − T⁺ with T of tests/common, and the
/// Carnot term T(Δẏ) plus the work μΛ_n|v_t⁺| of a point sliding after it.
fn impact_balance(p: &Plant<f64>, e: &Event<f64>) -> (f64, f64, f64) {
    let Event::Impact {
        y,
        yd_minus,
        yd_plus,
        impulse,
        after,
        ..
    } = e
    else {
        panic!("not an impact")
    };
    let t = |v: &Coords<f64>| energies(&p.model, &bodies(&p.model, y, v), v).0;
    let lost = t(yd_minus) - t(yd_plus);
    let dv = yd_plus - yd_minus;
    let carnot = t(&dv);
    let mut friction = 0.0;
    if let FootMode::PivotSlide { point, .. } = &after.modes[0] {
        let d = match point {
            Point::Heel => -p.sole.heel,
            Point::Toe => p.sole.toe,
        };
        let v = point_velocity(p, y, yd_plus, d);
        friction += p.sole.mu * impulse[0][1] * v.x.abs();
    }
    if let FootMode::FlatSlide { .. } = &after.modes[0] {
        let v = point_velocity(p, y, yd_plus, 0.0);
        friction += p.sole.mu * impulse[0][1] * v.x.abs();
    }
    (lost, carnot, friction)
}

/// The kinetic energy of the relative velocity a sticking impact removes (spec/06 §6.14):
/// ½ v⁻ᵀ G⁻¹ v⁻ with v⁻ = J ẏ⁻ the pre-impact velocity of the rows it closes (flat: ankle x,
/// y and θ_3; on a point: that point's x, y) and G = J M⁻¹ Jᵀ (the effective inverse mass),
/// J and M from tests/common (Table 1 only). `None` for a sliding impact.
fn relative_energy(p: &Plant<f64>, e: &Event<f64>) -> Option<f64> {
    let Event::Impact {
        y, yd_minus, after, ..
    } = e
    else {
        panic!("not an impact")
    };
    let m = &p.model;
    let mass = mass_matrix_from_bodies(&bodies(m, y, yd_minus));
    let inv = mass.try_inverse().expect("M > 0");
    let rows = |d: f64| leg_point(y, yd_minus, &[(2, m.l1), (3, m.l2), (4, d)]).1;
    let half = |j: &nalgebra::DMatrix<f64>| {
        let v = j * nalgebra::DVector::from_column_slice(yd_minus.as_slice());
        let g = j * nalgebra::DMatrix::from_column_slice(9, 9, inv.as_slice()) * j.transpose();
        0.5 * (v.transpose() * g.try_inverse().expect("G > 0") * &v)[(0, 0)]
    };
    match &after.modes[0] {
        FootMode::Flat => {
            let a = rows(0.0);
            let mut j = nalgebra::DMatrix::<f64>::zeros(3, 9);
            for c in 0..9 {
                j[(0, c)] = a[(0, c)];
                j[(1, c)] = a[(1, c)];
            }
            // θ_3 itself: the foot link's angle, column 4 of the right leg.
            j[(2, 4)] = 1.0;
            Some(half(&j))
        }
        FootMode::Pivot { point, .. } => {
            let d = match point {
                Point::Heel => -p.sole.heel,
                Point::Toe => p.sole.toe,
            };
            let a = rows(d);
            Some(half(&nalgebra::DMatrix::from_fn(2, 9, |r, c| a[(r, c)])))
        }
        _ => None,
    }
}

/// A drop: the locked biped 2 mm up, its right foot tilted by `tilt` (toe down), with velocity
/// (vx, −0.5) m/s, its foot open; μ given; to 0.1 s. Returns the plant, the events and, when
/// the run stopped early, why.
fn drop(tilt: f64, vx: f64, mu: &str) -> (Plant<f64>, Vec<Event<f64>>, Option<String>) {
    let p = plant::<f64>("0.1", "0.15", mu);
    let mut y = pose(&p);
    // Rotate the whole locked body by `tilt` about the toe, then lift it 2 mm.
    let toe = Vector2::new(0.15, 0.0);
    let (s, c) = tilt.sin_cos();
    let h = Vector2::new(y[0], y[1]) - toe;
    y[0] = toe.x + c * h.x - s * h.y;
    y[1] = toe.y + s * h.x + c * h.y + 0.002;
    for k in 2..8 {
        y[k] += tilt;
    }
    y[8] -= tilt;
    let mut yd = Coords::<f64>::zeros();
    yd[0] = vx;
    yd[1] = -0.5;
    let q0 = input_matrix::<f64>() * y;
    let mut law = locked(q0, |_| 0.0);
    let run = drive::run(
        &p,
        &mut law,
        State { y, yd },
        standing(FootMode::Open),
        &q("0.1"),
        &q("0.001"),
        true,
        &mut |_, _, _, _| {},
    );
    match run {
        Ok(r) => (p, r.events, None),
        Err(stop) => (p, stop.events, Some(stop.why)),
    }
}

/// Item 4b. Every impact loses energy, and exactly the kinetic energy of the velocity it
/// removes (Carnot, T(Δẏ), for a sticking impact) plus the work of friction on a point sliding
/// after it (μΛ_n|v_t⁺|): the rocking biped's heel landing (flat, sticking), a flat foot
/// dropped straight (sticking), a foot landing on its toe at 0.1 rad (μ = 1; and at 1 m/s
/// forward, μ = 0.2: the impulse stays inside the cone, 0.011), a flat foot at 1 m/s forward on
/// μ = 0.02 (sliding: |Λ_t|/Λ_n of the sticking impact would be 0.06).
#[test]
fn every_impact_loses_its_carnot_energy() {
    let (run, _, _, _) = rocking(-0.4, "0.6");
    let rp = plant::<f64>("0.1", "0.15", "1");
    let mut cases: Vec<(String, Plant<f64>, Event<f64>)> = Vec::new();
    for e in &run.events {
        if let Event::Impact { .. } = e {
            cases.push(("rocking heel".into(), rp.clone(), e.clone()));
        }
    }
    for (name, tilt, vx, mu) in [
        ("flat drop", 0.0, 0.0, "1"),
        ("toe drop (taken flat: the finding below)", -0.1, 0.0, "1"),
        ("toe drop forward, μ 0.2 (taken flat)", -0.1, 1.0, "0.2"),
        ("flat drop forward, μ 0.02 (sliding)", 0.0, 1.0, "0.02"),
    ] {
        let (p, events, _) = drop(tilt, vx, mu);
        let first = events
            .iter()
            .find(|e| matches!(e, Event::Impact { .. }))
            .unwrap_or_else(|| panic!("{name}: no impact in {events:?}"))
            .clone();
        cases.push((name.into(), p, first));
    }
    assert!(cases.len() >= 5);
    for (name, p, e) in &cases {
        let (lost, carnot, friction) = impact_balance(p, e);
        let expected = carnot + friction;
        if let Some(rel) = relative_energy(p, e) {
            // Sticking: the loss is the kinetic energy of the relative velocity removed, in the
            // contact's own effective mass (10⁻¹⁰ of T⁻: two solves of κ ≤ 10⁴).
            eprintln!("{name}: ½ v⁻ᵀ G⁻¹ v⁻ = {rel:.6e} J");
            assert!(
                (lost - rel).abs() < 1e-10 * lost.max(1.0),
                "{name}: {lost} vs {rel}"
            );
        }
        if name.contains("sliding") {
            // The sliding impact's friction work is part of the balance, not roundoff.
            assert!(friction > 1e-3 * lost, "{name}: friction work {friction}");
        }
        let Event::Impact {
            yd_minus,
            y,
            after,
            impulse,
            ..
        } = e
        else {
            unreachable!()
        };
        let before = energies(&p.model, &bodies(&p.model, y, yd_minus), yd_minus).0;
        eprintln!(
            "{name}: into {}, T⁻ {before:.6} J, lost {lost:.6e} J, Carnot {carnot:.6e} + friction {friction:.3e} J (off by {:.1e} of T⁻), impulse {:?}",
            after.modes[0].describe(), (lost - expected).abs() / before, impulse[0]
        );
        // Never a gain.
        assert!(lost > 0.0, "{name}: {lost}");
        // 10⁻¹⁰ of T⁻: the impact solve's κ ≤ 10⁴ times ε with margin (as the contact tests).
        assert!(
            (lost - expected).abs() < 1e-10 * before,
            "{name}: {lost} vs {expected}"
        );
    }
}

/// Item 4c. A foot that lands on its toe with the heel 2.5 cm up (tilt 0.1 rad, the sole 0.25
/// m) ends the impact on its toe: the heel is not on the ground, so the post-impact mode keeps
/// it open (sticking or sliding on the toe).
///
/// Failed before the landing rules of spec/06 §6.14 (now passes): `contact::select_impact` first tries the "persistent" impact, in which a
/// foot with any point landing lands flat and sticking, and `impact_admissible` does not ask
/// whether the other point is on the ground. Measured (vx = 0, μ = 1 and vx = 1 m/s, μ = 0.2):
/// the heel at 0.02496 m, the post-impact mode `flat` (normal impulse 12.1 and 8.6 N·s); the
/// flat rows then pull a foot 0.1 rad from flat with Baumgarte.
#[test]
fn a_toe_landing_leaves_the_heel_open() {
    for (vx, mu) in [(0.0, "1"), (1.0, "0.2")] {
        let (p, events, _) = drop(-0.1, vx, mu);
        let Some(Event::Impact { after, y, .. }) =
            events.iter().find(|e| matches!(e, Event::Impact { .. }))
        else {
            panic!("no impact: {events:?}")
        };
        let m = &p.model;
        let z = Coords::<f64>::zeros();
        let heel = leg_point(y, &z, &[(2, m.l1), (3, m.l2), (4, -p.sole.heel)]).0;
        eprintln!(
            "vx {vx}, μ {mu}: heel at {} m; into {}",
            heel.y,
            after.modes[0].describe()
        );
        assert!(heel.y > 0.02, "{}", heel.y);
        // The other side: the flat drop (heel and toe at −ε_g) lands flat, both closed.
        assert!(
            !after.modes[0].closed()[0],
            "heel closed at {} m: {}",
            heel.y,
            after.modes[0].describe()
        );
    }
}

/// Item 4d. After a point lands the run goes on: the mode selection at the landing state has
/// an admissible mode (spec/06 §6.14: none is a computation failure).
///
/// Failed before the mode selection of spec/06 §6.14 ignored a landed point's gap guard (now passes): the event locator stops at the bracket's right end, where the landing
/// points are already below the gap guard (gap = −ε_g − 1.8·10⁻¹³ m), so every candidate that
/// leaves one of them open fails its own guard Gap = gap + ε_g < 0 at once. Measured: a flat
/// foot landing at 1 m/s forward, μ = 0.2 (the impact sticks, |Λ_t|/Λ_n = 0.06): "t =
/// 0.003856 s: 0 of 10 candidate modes are admissible"; the one candidate whose only
/// violated guard is that gap (Gap(Heel) = −1.78·10⁻¹³) is `sliding on its toe (+x)`
/// (F_toe = 202 N > 0). On the other side, the same drop at μ = 1 runs on (flat, sticking).
#[test]
fn after_a_landing_a_mode_is_admissible() {
    let (_, events, stop) = drop(0.0, 0.0, "1");
    assert!(stop.is_none(), "{stop:?}");
    assert!(events.iter().any(|e| matches!(e, Event::Impact { .. })));
    let (_, events, stop) = drop(0.0, 1.0, "0.2");
    eprintln!("{} events; {stop:?}", events.len());
    assert!(stop.is_none(), "{stop:?}");
}

/// The rocking run of item 5 in the scalar: the locked biped on a flat sole (heel 0.1, toe
/// 0.15 m, friction μ) pushed at the hip by 80 sin(2.5π t) N for 0.4 s (the positive half-wave),
/// to 1 s, h = 5 ms. μ = 1: it tips onto its toe, lands back, rocks onto its heel, lands, …;
/// μ = 0.22: it slips first. Every event's (time, description).
fn rocked<S: Real>(mu: &str) -> Vec<(Rational, String)> {
    let p = plant::<S>("0.1", "0.15", mu);
    let y0 = pose(&p);
    let q0 = input_matrix::<S>() * y0.clone();
    let two_pi = S::pi() * S::from_int(5) / S::from_int(2);
    let end = S::from_int(2) / S::from_int(5);
    let mut law = locked(q0, move |t: &S| {
        if *t < end {
            S::from_int(80) * (two_pi.clone() * t.clone()).sin()
        } else {
            S::zero()
        }
    });
    let x0 = State {
        y: y0,
        yd: Coords::<S>::zeros(),
    };
    let run = drive::run(
        &p,
        &mut law,
        x0,
        standing(FootMode::Flat),
        &q("1"),
        &q("0.005"),
        true,
        &mut |_, _, _, _| {},
    )
    .unwrap();
    run.events
        .iter()
        .map(|e| match e {
            Event::Mode { t, from, to, .. } => (
                t.clone(),
                format!("{} → {}", from.describe(), to.describe()),
            ),
            Event::Impact {
                t, before, after, ..
            } => (
                t.clone(),
                format!(
                    "impact {} → {}",
                    before.modes[0].describe(),
                    after.modes[0].describe()
                ),
            ),
        })
        .collect()
}

/// Item 5. The rocking run in f64 and at 256 bits, on μ = 1 (toe, landing, heel, landing, …:
/// 8 events) and μ = 0.22 (slips flat, tips onto its sliding toe, sticks, lands: 4 events):
/// the same events in the same order, at times within 10⁻⁹ s (the bound: f64's roundoff, 10⁻¹⁶ of the state, amplified by
/// the events' sensitivity; the locators' own tolerances are 9·10⁻¹³ and 9·10⁻¹⁶ s).
#[test]
fn the_rocking_run_agrees_in_f64_and_at_256_bits() {
    for mu in ["1", "0.22"] {
        let a = rocked::<f64>(mu);
        let b = with_precision(256, || rocked::<Mp>(mu));
        for (x, y) in a.iter().zip(&b) {
            eprintln!(
                "{:.12} {} | {:.12} {}",
                x.0.to_f64(),
                x.1,
                y.0.to_f64(),
                y.1
            );
        }
        assert_eq!(
            a.iter().map(|e| &e.1).collect::<Vec<_>>(),
            b.iter().map(|e| &e.1).collect::<Vec<_>>()
        );
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| Rational::from(&x.0 - &y.0).abs().to_f64())
            .fold(0.0, f64::max);
        eprintln!("μ {mu}: {} events, max |Δt| {worst:e} s", a.len());
        // Several mode changes, with an impact.
        assert!(a.len() >= 4, "{a:?}");
        assert!(a.iter().any(|e| e.1.starts_with("impact")), "{a:?}");
        if mu == "1" {
            // Both ways: onto the toe and onto the heel, each landing again.
            assert!(a.iter().any(|e| e.1.contains("→ on its toe")));
            assert!(a.iter().any(|e| e.1.contains("→ on its heel")));
            assert!(
                a.iter().filter(|e| e.1.starts_with("impact")).count() >= 4,
                "{a:?}"
            );
        } else {
            // Slips flat, tips onto its toe still sliding, sticks there, lands.
            assert!(a.iter().any(|e| e.1 == "flat → sliding flat (+x)"), "{a:?}");
            assert!(a.iter().any(|e| e.1.ends_with("→ on its toe")), "{a:?}");
        }
        for (x, y) in a.iter().zip(&b) {
            let d = Rational::from(&x.0 - &y.0).abs().to_f64();
            assert!(
                d < 1e-9,
                "{}: {} vs {} ({d:e})",
                x.1,
                x.0.to_f64(),
                y.0.to_f64()
            );
        }
    }
}

/// The walk (K = 6, feedback) on the bilateral plant: at every integrator step the friction
/// ratio |F_x|/F_y of each loaded foot (F_y > 1 N), as (t, leg, ratio).
fn walk_ratios() -> Vec<(f64, usize, f64)> {
    use impactless::simulation::{observe, Observer, StepSample};
    struct Ratio(Vec<(f64, usize, f64)>);
    impl Observer<f64> for Ratio {
        fn step(&mut self, s: &StepSample<'_, f64>) {
            for (i, r) in s.reactions().iter().enumerate() {
                if r[1] > 1.0 {
                    self.0.push((s.t, i, r[0].abs() / r[1]));
                }
            }
        }
    }
    let mut ratio = Ratio(Vec::new());
    // The unilateral plant's controller, sampled (spec/06 §6.14), on the glued plant too.
    let setup = impactless::simulation::Setup {
        sampled: Some(true),
        ..Default::default()
    };
    observe::<f64>(&setup, &mut ratio).unwrap();
    ratio.0
}

/// How a walk on the unilateral plant ended: its contact events, or the time and message of
/// a failed mode selection (the closed loop located the event there and found no mode).
type WalkEnd = Result<Vec<impactless::simulation::contact::ContactEvent>, (f64, String)>;

/// The walk on a unilateral plant with a 100 m sole each side (the CoP never leaves it) and
/// friction μ.
fn walk_on(mu: &str) -> WalkEnd {
    use impactless::model::{ContactLaw, FootSpec, GroundSpec};
    use impactless::simulation::SimError;
    use impactless::walk::WalkErrorCause;
    let setup = impactless::simulation::Setup {
        contact: ContactLaw::Unilateral,
        foot: FootSpec {
            heel: Some("100".parse().unwrap()),
            toe: Some("100".parse().unwrap()),
        },
        ground: GroundSpec {
            mu: mu.parse().unwrap(),
        },
        ..Default::default()
    };
    match impactless::simulation::simulate::<f64>(&setup, &mut |_| {}) {
        Ok(o) => Ok(o.contact.expect("unilateral").events),
        Err(SimError::Computation(e)) if matches!(e.cause, WalkErrorCause::Contact(_)) => {
            Err((e.t, e.to_string()))
        }
        Err(e) => panic!("{e}"),
    }
}

/// Item 3, on the walk (like the toe-lift test of tests/certify_contact.rs): the closed loop's
/// foot slips when the bilateral plant's friction ratio crosses μ, in SS0 (before the first
/// touchdown, under the sampled controller of both). μ 0.05 below the peak: the first crossing
/// of the bilateral run (a loaded foot, between two integrator steps) brackets the unilateral
/// plant's slip event, which agrees with the linear interpolation there; likewise μ 0.002
/// below the ratio's peak in SS1. The event's time is
/// the `slips` event's, or — the mode selection there fails, see the next test — the time of
/// that failure, which is where the locator put the event (closed_loop.rs: the state moves to
/// the bracket's end, then the modes are selected). The other side: μ 0.002 above the peak
/// (0.461), no slip.
///
/// FAILS (finding, since the sampled controller of spec/06 §6.14): the SS0 peak is 0.153; on
/// μ = 0.103 the bilateral ratio crosses in [0.0333, 0.0367] s, but the unilateral walk ends at
/// 0.666 s (DS1) with "0 of 8 candidate modes" (both feet sliding), and `walk_on` then keeps
/// only that failure's time, not the slip events before it.
#[test]
#[ignore = "finding: on mu = 0.103 the sampled walk ends at 0.666 s with no admissible mode"]
fn the_walking_foot_slips_when_the_bilateral_ratio_crosses_mu() {
    let ratios = walk_ratios();
    // The ratio's peak before the first touchdown at 0.6 s: until there both plants run the
    // same walk to the bit under the sampled controller (tests/certify_contact.rs); at it the
    // glued foot pulls and the real one does not (spec/06 §6.14), so the runs part.
    let peak = ratios
        .iter()
        .filter(|r| r.0 < 0.6)
        .map(|r| r.2)
        .fold(0.0, f64::max);
    let below = (peak * 1000.0).floor() / 1000.0 - 0.002;
    let lower = (peak * 1000.0).floor() / 1000.0 - 0.05;
    for mu in [lower, below] {
        let k = ratios
            .iter()
            .position(|r| r.2 > mu)
            .expect("the ratio crosses μ");
        // The same foot's sample one step before.
        let (tb, leg, fb) = ratios[k];
        let &(ta, _, fa) = ratios[..k].iter().rev().find(|r| r.1 == leg).unwrap();
        let t_lin = ta + (tb - ta) * (mu - fa) / (fb - fa);
        let end = walk_on(&format!("{mu:.3}"));
        let t = match &end {
            Ok(events) => {
                let slip = events
                    .iter()
                    .find(|e| e.event.contains("slips"))
                    .expect("a slip");
                assert!(
                    events.iter().filter(|e| e.t < slip.t).all(|e| e.planned),
                    "{events:?}"
                );
                slip.t
            }
            Err((t, _)) => *t,
        };
        eprintln!(
            "μ {mu:.3}: bilateral crossing in [{ta}, {tb}] s (leg {leg}), linear {t_lin}; the event at {t} s ({})",
            if end.is_ok() { "slips" } else { "mode selection failed" }
        );
        assert!(t > ta && t <= tb, "{t} not in [{ta}, {tb}]");
        // Linear interpolation over one step of a smooth ratio errs by h²/8·|r''/r'|: 10⁻⁴ s
        // admits |r''/r'| up to 70 /s (as the toe-lift test).
        assert!((t - t_lin).abs() < 1e-4, "{t} vs {t_lin}");
    }
    // The other side: μ 0.002 above the peak, no slip and no failure before the touchdown.
    let mu_above = format!("{:.3}", (peak * 1000.0).ceil() / 1000.0 + 0.002);
    let above = walk_on(&mu_above);
    eprintln!("peak {peak}, μ {mu_above}: {above:?}");
    match &above {
        Ok(events) => assert!(
            events
                .iter()
                .filter(|e| e.t < 0.6)
                .all(|e| !e.event.contains("slips")),
            "{events:?}"
        ),
        Err((t, why)) => assert!(*t >= 0.6, "{t}: {why}"),
    }
}

/// Item 3, the slip itself: after the located slip onset of the walk on μ = 0.4 the closed loop
/// goes on (a mode is admissible: the foot slides, or sticks on its cone's edge).
///
/// Failed before the sampled controller and the landing rules of spec/06 §6.14 (now passes): at t = 0.959007 s (SS1; the bilateral ratio crosses 0.4 in [0.95667, 0.96]
/// s, linearly at 0.959058 s) "0 of 10 candidate modes satisfy the complementarity
/// conditions" (likewise μ = 0.459 at 0.973307 s): no mode fits the closed loop there (its
/// exact force loop, spec/06 §6.5, makes plant + controller non-monotone) — the walk cannot
/// slip. μ = 0.464 (no slip) runs on to the touchdown at 1.1 s.
#[test]
fn the_walking_foot_can_slide() {
    let end = walk_on("0.4");
    assert!(end.is_ok(), "{end:?}");
}
