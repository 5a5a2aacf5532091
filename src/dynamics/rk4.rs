//! Classical fixed-step RK4 of either vehicle model, all lanes in lockstep.
//!
//! The state is a [`BogieState`] in both models: the wheelset model uses its first
//! wheelset only (`bogie` false: the frame and the trailing wheelset are neither
//! integrated nor read), so one step loop, compiled once per lane type and instruction
//! set, serves both, and the wheelset model's operations are those of its own right-hand
//! side ([`super::rhs`]) in the same order, bit for bit.

use super::bogie::{bogie_motion, BogieLanes, BogieState, Shape};
use super::rhs::{contact_sums, ground_suspension, wheelset_motion};
use super::{Lookup, ModelLanes, Outputs, State, TrackSample};
use crate::contact::fastsim::{Grid, Solver};
use crate::lane::Lane;

/// The track under wheelset `wheelset` of each lane at a stage: `sample(offset, x,
/// wheelset)` at s = V (t + offset) + x − b, b = 0 for the leading wheelset and the lane's
/// wheelbase 2a for the trailing one (m). A trait rather than a closure so that the call
/// inlines into the caller's instruction-set context (closures cannot be marked
/// `#[inline(always)]`).
pub trait TrackSource<L: Lane> {
    fn sample(&mut self, offset: f64, x: L, wheelset: usize) -> TrackSample<L>;
}

/// The vehicle's time derivative at `st` and each wheelset's outputs (the second is
/// unused in the wheelset model). `offset` is the stage's time offset (s).
///
/// Each wheelset's contact is evaluated at one call site, in a loop over the wheelsets,
/// so that the contact kernel is compiled once per step loop whichever model runs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn vehicle_rhs<L: Lane>(
    m: &ModelLanes<L>,
    b: &BogieLanes<L>,
    bogie: bool,
    grid: &Grid,
    lookups: &mut [Option<Lookup<'_, L>>; 2],
    track: &mut impl TrackSource<L>,
    offset: f64,
    st: &BogieState<L>,
    solver: impl Solver,
) -> (BogieState<L>, [Outputs<L>; 2]) {
    let wheelsets = if bogie { 2 } else { 1 };
    let mut contacts = [([L::zero(); 5], Outputs::zero()); 2];
    for j in 0..wheelsets {
        let w = &st.wheelsets[j];
        let tr = track.sample(offset, w.q[0], j);
        contacts[j] = contact_sums(m, grid, lookups[j].as_mut(), &tr, w, solver);
    }
    if bogie {
        return bogie_motion(m, b, st, contacts);
    }
    let [(mut sums, mut out), (_, unused)] = contacts;
    let w = &st.wheelsets[0];
    let dd = ground_suspension(m, w, &mut sums);
    let mut d = BogieState::zero();
    d.wheelsets[0] = State { d: dd, ..wheelset_motion(m, w, &sums, &mut out) };
    (d, [out, unused])
}

/// One RK4 step of length `dt` of either model. Returns the new state, the outputs of the
/// first stage (the state at the start of the step), which feed the objectives, and the
/// first stage's derivative (the frame's accelerations feed the bogie's Γc).
///
/// The four stages run in a loop around one call site of [`vehicle_rhs`] so that the
/// whole step inlines into the caller's instruction-set context (`crate::batch::isa`)
/// without four copies of the contact kernel.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rk4_step<L: Lane>(
    m: &ModelLanes<L>,
    b: &BogieLanes<L>,
    shape: Shape,
    grid: &Grid,
    lookups: &mut [Option<Lookup<'_, L>>; 2],
    st: &BogieState<L>,
    dt: f64,
    track: &mut impl TrackSource<L>,
    solver: impl Solver,
) -> (BogieState<L>, [Outputs<L>; 2], BogieState<L>) {
    // Stage k evaluates at st + C[k] dt · k_{k−1}, time offset C[k] dt; weights 1, 2, 2, 1.
    const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
    const W: [f64; 4] = [1.0, 2.0, 2.0, 1.0];
    let mut k_prev = BogieState::<L>::zero();
    let mut sum = BogieState::<L>::zero();
    let mut first: Option<[Outputs<L>; 2]> = None;
    let mut k1 = BogieState::<L>::zero();
    for s in 0..4 {
        let stage = if s == 0 { *st } else { st.axpy_bodies(L::splat(C[s] * dt), &k_prev, shape) };
        let (k, out) = vehicle_rhs(m, b, shape.bogie, grid, lookups, track, C[s] * dt, &stage, solver);
        if s == 0 {
            first = Some(out);
            sum = k;
            k1 = k;
        } else {
            sum.add_scaled(L::splat(W[s]), &k, shape);
        }
        k_prev = k;
    }
    let r = st.axpy_bodies(L::splat(dt / 6.0), &sum, shape);
    (r, first.expect("stage 0 ran"), k1)
}
