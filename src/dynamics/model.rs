//! Per-lane constants of the model, precomputed on the host from parameters, scenario,
//! dampers and speed. The kernel sees only these numbers, never `Params`.
//!
//! The field list is written once (the `model_fields!` invocation below) and generates:
//! [`ModelScalars`] (one candidate, f64), the structure-of-arrays layout used by
//! `crate::layout::Batch` (field k of lane i at `soa[k * padded + i]`, the form a GPU
//! buffer takes as-is), the index enum [`ModelField`], and [`ModelLanes::load`], which
//! reads `L::WIDTH` consecutive lanes. `crate::layout::wgsl_constants` prints the same
//! indices for the shaders.

use crate::lane::Lane;

macro_rules! model_fields {
    ($($(#[$doc:meta])* $f:ident),* $(,)?) => {
        /// The model constants of one candidate, f64 (host side). Built by
        /// `crate::sim::setup::model_scalars`.
        #[derive(Clone, Copy, Debug, PartialEq, Default)]
        #[repr(C)]
        pub struct ModelScalars {
            $($(#[$doc])* pub $f: f64,)*
        }

        /// The raw fields of `L::WIDTH` candidates, one lane each.
        #[derive(Clone, Copy, Debug)]
        pub struct ModelRaw<L: Lane> {
            $(pub $f: L,)*
        }

        /// The index of each field in the SoA buffer (`soa[f as usize * padded + i]`),
        /// generated from the same list, so no code searches a field by its name.
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(usize)]
        pub enum ModelField {
            $($f,)*
        }

        impl ModelScalars {
            /// Field names in SoA order.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($f)),*];

            /// Writes this candidate into lane `i` of a SoA buffer of `padded` lanes.
            pub fn write_soa(&self, soa: &mut [f64], padded: usize, i: usize) {
                let mut k = 0;
                $(
                    soa[k * padded + i] = self.$f;
                    k += 1;
                )*
                let _ = k;
            }
        }

        impl<L: Lane> ModelRaw<L> {
            /// Loads lanes [base, base + L::WIDTH) of a SoA buffer of `padded` lanes.
            #[inline(always)]
            pub fn load(soa: &[f64], padded: usize, base: usize) -> Self {
                let mut k = 0;
                $(
                    let $f = L::from_fn(|l| soa[k * padded + base + l]);
                    k += 1;
                )*
                let _ = k;
                ModelRaw { $($f,)* }
            }
        }
    };
}

model_fields!(
    /// Wheelset mass m, kg.
    mass,
    /// Roll and yaw inertia, kg m².
    ixx,
    izz,
    /// Iyy Ω, the axle's spin angular momentum, N m s.
    iyy_omega,
    /// External vertical load W, N.
    load,
    gravity,
    /// Totals over the two axle boxes: 2Kx, 2Ky, 2Kz (N/m), 2Cx, 2Cy, 2Cz (N s/m).
    kx2,
    ky2,
    kz2,
    cx2,
    cy2,
    cz2,
    /// Relaxation rates k/c (1/s) of the longitudinal, lateral and vertical dampers'
    /// Maxwell elements (their series stiffness k per damper); 0 for a rigid damper (the
    /// paper's), and also where c/k is below the time step (docs/model.md §5).
    maxwell_rate_x,
    maxwell_rate_y,
    maxwell_rate_z,
    /// Lateral arm squared b_s², m².
    arm2,
    /// Forward speed V, m/s.
    speed,
    /// Curvature κ, 1/m; cos and sin of the cant angle.
    curvature,
    cos_cant,
    sin_cant,
    /// Half distance between contact points a0 and rolling radius r0, m.
    a0,
    r0,
    cos_d0,
    sin_d0,
    /// Hertz constant K_H (N/m^1.5) and static penetration along the normal (m).
    k_hertz,
    delta_stat,
    /// Normal-contact damping, N s/m.
    c_normal,
    /// Semi-axes at the reference load `n_ref`; a, b ∝ (N/n_ref)^{1/3}.
    a_ref,
    b_ref,
    n_ref,
    /// Friction coefficient.
    mu,
    /// FASTSIM flexibilities per unit semi-axis a (m/Pa per m).
    l1_per_a,
    l2_per_a,
    l3_per_a,
    /// Equivalent conicity λ (0 in the paper geometry).
    conicity,
    /// Flange gap (m), stiffness (N/m), damping (N s/m), derailment overlap (m).
    flange_gap,
    flange_k,
    flange_c,
    derail_overlap,
    /// Flange friction coefficient μ_f (0: a frictionless flange, the paper geometry's
    /// default in the wheelset model) and the flange contact's rolling radius above the
    /// tread's, Δr_f (m): the paper and conicity geometries (docs/model.md §4.5).
    flange_mu,
    flange_dr,
    /// Speed ramp (issue 10, GENSYS-style critical speed): dV/dt (m/s², 0 for a constant
    /// speed) from time `ramp_start` (s) on: V(t) = V0 + a max(0, t − t_r).
    speed_ramp,
    ramp_start,
    /// Nadal's Y/Q limit at the flange angle (a very large number where the geometry has
    /// no flange profile: paper and conicity).
    nadal_limit,
    /// Wheelsets of the vehicle model: 1 (the paper's wheelset to a fixed frame) or 2 (the
    /// bogie, `dynamics::bogie`; one value per batch, `layout::Batch::bogie`).
    wheelsets,
    /// The bogie (zero in the wheelset model; `dynamics::bogie::BogieScalars`): frame mass
    /// (kg) and inertias (kg m²), semi-wheelbase a (m), secondary totals over the two sides
    /// 2Kx2, 2Ky2, 2Kz2 (N/m), 2Cy2, 2Cz2 (N s/m), its arm squared b2² (m²), yaw damping
    /// (N m s/rad).
    frame_mass,
    frame_ixx,
    frame_iyy,
    frame_izz,
    semi_wheelbase,
    sec_kx2,
    sec_ky2,
    sec_kz2,
    sec_cy2,
    sec_cz2,
    sec_arm2,
    yaw_damping,
);

impl ModelScalars {
    /// The relaxation rates of the dampers behind each of the five suspension force sums,
    /// in `State::d` order [x, y, z, φ, ψ] (the roll pair is the vertical dampers, the yaw
    /// pair the longitudinal ones); 0 where the damper is rigid.
    pub fn maxwell_rates(&self) -> [f64; 5] {
        let (x, y, z) = (self.maxwell_rate_x, self.maxwell_rate_y, self.maxwell_rate_z);
        [x, y, z, z, x]
    }
}

/// Number of f64 fields per candidate in the SoA buffer.
pub const MODEL_FIELDS: usize = ModelScalars::FIELDS.len();

/// The kernel's view of `L::WIDTH` candidates: raw fields plus derived reciprocals
/// (computed in the lane type, so every backend derives them the same way).
#[derive(Clone, Copy, Debug)]
pub struct ModelLanes<L: Lane> {
    pub raw: ModelRaw<L>,
    pub inv_mass: L,
    pub inv_ixx: L,
    pub inv_izz: L,
    pub inv_speed: L,
    pub inv_r0: L,
    pub inv_n_ref: L,
}

impl<L: Lane> std::ops::Deref for ModelLanes<L> {
    type Target = ModelRaw<L>;
    fn deref(&self) -> &ModelRaw<L> {
        &self.raw
    }
}

impl<L: Lane> ModelLanes<L> {
    #[inline(always)]
    pub fn from_raw(raw: ModelRaw<L>) -> Self {
        let one = L::splat(1.0);
        ModelLanes {
            inv_mass: one / raw.mass,
            inv_ixx: one / raw.ixx,
            inv_izz: one / raw.izz,
            inv_speed: one / raw.speed,
            inv_r0: one / raw.r0,
            inv_n_ref: one / raw.n_ref,
            raw,
        }
    }

    /// These constants at time t (s) under the lanes' speed ramps: the speed
    /// V0 + a max(0, t − t_r), its reciprocal and the spin momentum Iyy V / r0. Lanes
    /// without a ramp keep theirs bit for bit.
    #[inline(always)]
    pub fn at_time(&self, t: f64) -> Self {
        let zero = L::zero();
        let raw = &self.raw;
        let ramped = L::or(raw.speed_ramp.lt(zero), raw.speed_ramp.gt(zero));
        let tau = (L::splat(t) - raw.ramp_start).max(zero);
        let v = raw.speed + raw.speed_ramp * tau;
        let mut m = *self;
        m.raw.speed = L::select(ramped, v, raw.speed);
        m.inv_speed = L::select(ramped, L::splat(1.0) / v, self.inv_speed);
        m.raw.iyy_omega = L::select(ramped, raw.iyy_omega * v / raw.speed, raw.iyy_omega);
        m
    }

    /// Lanes [base, base + WIDTH) of a SoA buffer.
    #[inline(always)]
    pub fn load(soa: &[f64], padded: usize, base: usize) -> Self {
        Self::from_raw(ModelRaw::load(soa, padded, base))
    }

    /// Gathers `L::WIDTH` candidates (`lanes.len() == L::WIDTH`).
    pub fn gather(lanes: &[ModelScalars]) -> Self {
        assert_eq!(lanes.len(), L::WIDTH);
        let mut soa = vec![0.0; MODEL_FIELDS * lanes.len()];
        for (i, m) in lanes.iter().enumerate() {
            m.write_soa(&mut soa, lanes.len(), i);
        }
        Self::load(&soa, lanes.len(), 0)
    }
}
