//! The classical fourth-order Runge–Kutta step (spec/06-feedback-and-simulation.md §6.8),
//! generic over the scalar and the state, with the first stage supplied by the caller (it is
//! the closed-loop evaluation at the step's start, also used for the output row).

use crate::scalar::Real;

/// A state an explicit Runge–Kutta method can combine: x + k·d.
pub trait OdeState<S: Real>: Clone {
    /// `self + k·d`.
    fn add_scaled(&self, k: &S, d: &Self) -> Self;
}

/// One RK4 step of length `h` from (t, x): k1 given, k2 = f(t + h/2, x + h/2 k1),
/// k3 = f(t + h/2, x + h/2 k2), k4 = f(t + h, x + h k3);
/// x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4). `f(stage, x)` gets the stage number 2, 3, 4 (the
/// caller knows the stage times; the step lands exactly on t + h).
pub fn rk4_step<S: Real, X: OdeState<S>, E>(
    x: &X,
    h: &S,
    k1: &X,
    mut f: impl FnMut(u8, &X) -> Result<X, E>,
) -> Result<X, E> {
    let half = h.clone() / S::from_int(2);
    let k2 = f(2, &x.add_scaled(&half, k1))?;
    let k3 = f(3, &x.add_scaled(&half, &k2))?;
    let k4 = f(4, &x.add_scaled(h, &k3))?;
    let sixth = h.clone() / S::from_int(6);
    let third = h.clone() / S::from_int(3);
    Ok(x.add_scaled(&sixth, k1)
        .add_scaled(&third, &k2)
        .add_scaled(&third, &k3)
        .add_scaled(&sixth, &k4))
}
