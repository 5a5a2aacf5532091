//! Running sums of the objectives inside the lockstep step loop, generic over [`Lane`].
//!
//! Each step contributes the outputs at its start state (RK4's first stage), so the
//! integrals are left-rectangle sums over the window's steps [n0, n1):
//! `Γw² = (1/T) Σ ½ (T_γL² + T_γR²) dt`, `Γc² = (1/T) Σ |a|² dt` with T = (n1 − n0) dt
//! (the bogie model's terms: `sim::run`).

use crate::dynamics::Outputs;
use crate::lane::Lane;

#[derive(Clone, Copy, Debug)]
pub struct Accumulators<L: Lane> {
    /// Σ ½ (T_γL² + T_γR²) and Σ |a|² (Kahan-compensated: tens of thousands of terms would
    /// otherwise cost f32 lanes ~1e-3 of relative accuracy).
    pub wear_sq: L,
    pub accel_sq: L,
    pub wear_c: L,
    pub accel_c: L,
    pub max_abs_y: L,
    pub flange_steps: L,
    pub peak_flange: L,
    /// Σ ½ (T_fL² + T_fR²), the flange's part of the wear (Kahan-compensated).
    pub flange_wear_sq: L,
    pub flange_wear_c: L,
}

impl<L: Lane> Accumulators<L> {
    pub fn new() -> Self {
        let z = L::zero();
        Accumulators {
            wear_sq: z,
            accel_sq: z,
            wear_c: z,
            accel_c: z,
            max_abs_y: z,
            flange_steps: z,
            peak_flange: z,
            flange_wear_sq: z,
            flange_wear_c: z,
        }
    }

    /// Adds one step's outputs of the wheelset model for the lanes in `in_window`.
    #[inline(always)]
    pub fn add(&mut self, in_window: L::Mask, out: &Outputs<L>, y: L) {
        let half = L::splat(0.5);
        let w = half * (out.wear[0] * out.wear[0] + out.wear[1] * out.wear[1]);
        let [ax, ay, az] = out.accel;
        let a2 = ax * ax + ay * ay + az * az;
        self.add_terms(in_window, w, a2, std::slice::from_ref(out), y);
    }

    /// Adds one step for the lanes in `in_window`: the wear integrand `w`, the comfort
    /// integrand `a2`, the flange contact of the wheels of `outs` (any touching counts
    /// the step; the largest force) and the lateral displacement `y`.
    #[inline(always)]
    pub fn add_terms(&mut self, in_window: L::Mask, w: L, a2: L, outs: &[Outputs<L>], y: L) {
        let z = L::zero();
        kahan_add(&mut self.wear_sq, &mut self.wear_c, L::select(in_window, w, z));
        kahan_add(&mut self.accel_sq, &mut self.accel_c, L::select(in_window, a2, z));
        self.max_abs_y = L::select(in_window, self.max_abs_y.max(y.abs()), self.max_abs_y);
        let touch = |o: &Outputs<L>| L::or(o.flange_overlap[0].gt(z), o.flange_overlap[1].gt(z));
        let force = |o: &Outputs<L>| o.flange_force[0].abs().max(o.flange_force[1].abs());
        let (mut touching, mut f) = (touch(&outs[0]), force(&outs[0]));
        for out in &outs[1..] {
            touching = L::or(touching, touch(out));
            f = f.max(force(out));
        }
        self.flange_steps += L::select(L::and(in_window, touching), L::splat(1.0), z);
        self.peak_flange = L::select(in_window, self.peak_flange.max(f), self.peak_flange);
        let fw = flange_wear_sq(&outs[0]);
        kahan_add(&mut self.flange_wear_sq, &mut self.flange_wear_c, L::select(in_window, fw, z));
    }
}

impl<L: Lane> Default for Accumulators<L> {
    fn default() -> Self {
        Self::new()
    }
}

/// ½ (T_fL² + T_fR²) of one wheelset's outputs: the flange's part of its wear integrand.
#[inline(always)]
pub fn flange_wear_sq<L: Lane>(o: &Outputs<L>) -> L {
    L::splat(0.5) * (o.flange_wear[0] * o.flange_wear[0] + o.flange_wear[1] * o.flange_wear[1])
}

/// Kahan summation `s += x` with compensation `c` (no FMA, so every backend rounds alike).
#[inline(always)]
pub fn kahan_add<L: Lane>(s: &mut L, c: &mut L, x: L) {
    let y = x - *c;
    let t = *s + y;
    *c = (t - *s) - y;
    *s = t;
}
