//! The 5-DOF wheelset on a bogie frame driven along the track centre line (SPEC §5,
//! derivation in docs/model.md): right-hand side and classical RK4, generic over [`Lane`].

pub mod bogie;
pub mod model;
pub mod profile;
pub mod rhs;
pub mod rk4;
pub mod steady;

pub use model::{ModelLanes, ModelScalars};
pub use profile::{Lookup, ProfileTable};
pub use rhs::{
    contact_sums, damper_sums, flange_friction, ground_suspension, rhs, rhs_f32, rhs_f64, rhs_f64_linear,
    wheelset_motion, FlangeFriction, Outputs, TrackSample,
};
pub use rk4::{rk4_step, vehicle_rhs, TrackSource};

use crate::lane::Lane;

/// Generalised coordinates q = [x, y, z, ψ, φ] and their rates, relative to the track frame.
/// `x = s − V t` is the longitudinal suspension deflection (kept instead of s for precision).
#[derive(Clone, Copy, Debug)]
pub struct State<L: Lane> {
    pub q: [L; 5],
    pub v: [L; 5],
    /// The primary dampers' Maxwell states (issue 19; docs/model.md §5, "Dampers with
    /// series stiffness"), in the order of the force sums [x, y, z, φ, ψ]: each the force
    /// (or, for φ and ψ, the moment over b_s²) that the damper pairs transmit, whose
    /// rigid value is [2Cx ẋ, 2Cy ẏ, 2Cz ż, 2Cz φ̇, 2Cx ψ̇] (relative to what they join).
    /// Zero and unused where a damper has no series stiffness (the paper's).
    pub d: [L; 5],
}

/// Indices into [`State::q`] and [`State::v`].
pub const X: usize = 0;
pub const Y: usize = 1;
pub const Z: usize = 2;
pub const PSI: usize = 3;
pub const PHI: usize = 4;

impl<L: Lane> State<L> {
    pub fn zero() -> Self {
        State { q: [L::zero(); 5], v: [L::zero(); 5], d: [L::zero(); 5] }
    }

    /// `self + h · d` (d a derivative: d.q = rates, d.v = accelerations, d.d the
    /// dampers' rates).
    #[inline(always)]
    pub fn axpy(&self, h: L, d: &State<L>) -> State<L> {
        self.axpy_with(h, d, true)
    }

    /// [`State::axpy`], the damper states only with `dampers` (otherwise copied: a model
    /// without Maxwell dampers keeps them at 0).
    #[inline(always)]
    pub fn axpy_with(&self, h: L, d: &State<L>, dampers: bool) -> State<L> {
        let mut r = *self;
        for i in 0..5 {
            r.q[i] = self.q[i] + h * d.q[i];
            r.v[i] = self.v[i] + h * d.v[i];
        }
        if dampers {
            for i in 0..5 {
                r.d[i] = self.d[i] + h * d.d[i];
            }
        }
        r
    }

    /// Lanes whose every component is finite.
    #[inline(always)]
    pub fn finite(&self) -> L::Mask {
        self.finite_with(true)
    }

    /// [`State::finite`], the damper states only with `dampers`.
    #[inline(always)]
    pub fn finite_with(&self, dampers: bool) -> L::Mask {
        let mut m = L::mask_splat(true);
        for i in 0..5 {
            m = L::and(m, L::and(self.q[i].is_finite(), self.v[i].is_finite()));
        }
        if dampers {
            for i in 0..5 {
                m = L::and(m, self.d[i].is_finite());
            }
        }
        m
    }

    /// Per-lane select of whole states.
    #[inline(always)]
    pub fn select(m: L::Mask, a: &State<L>, b: &State<L>) -> State<L> {
        State::select_with(m, a, b, true)
    }

    /// [`State::select`], the damper states only with `dampers` (otherwise `b`'s).
    #[inline(always)]
    pub fn select_with(m: L::Mask, a: &State<L>, b: &State<L>, dampers: bool) -> State<L> {
        let mut r = *b;
        for i in 0..5 {
            r.q[i] = L::select(m, a.q[i], b.q[i]);
            r.v[i] = L::select(m, a.v[i], b.v[i]);
        }
        if dampers {
            for i in 0..5 {
                r.d[i] = L::select(m, a.d[i], b.d[i]);
            }
        }
        r
    }
}
