//! The contact-geometry table the kernels sample: a flat, uniform grid over the lateral
//! shift `y − y_r`, one interpolation function, no search (so SIMD lanes and a WGSL shader
//! can mirror it operation for operation).
//!
//! # Layout
//! `fields[k * N_FIELDS + f]` is field `f` at node `k`, `y_k = y0 + k·dy`, `k = 0..n`
//! (node-major: one node's fields are contiguous). Field order (SI units):
//!
//! | index | name | unit | meaning |
//! |---|---|---|---|
//! | 0 | `roll` | rad | wheelset roll, positive lifts the left wheel |
//! | 1 | `z` | m | axle height above the rail tops minus r0 |
//! | 2, 3 | `r_left`, `r_right` | m | rolling radius of the touching point |
//! | 4, 5 | `delta_left`, `delta_right` | rad | contact angle of the touching point (both positive towards the track centre) |
//! | 6, 7 | `y_left`, `y_right` | m | track-frame lateral position of the touching point |
//! | 8, 9 | `zc_left`, `zc_right` | m | track-frame height of the touching point |
//! | 10 + 13·s + q | slot `s`, quantity `q` | | `s = 2·wheel + region`, wheel 0 left / 1 right, region 0 tread / 1 flange |
//!
//! Slot quantities `q` ([`slot`]): 0 `gap` (m, 0 for the touching candidate, [`GAP_NONE`]
//! where the region has none), 1 `rolling_radius` (m), 2 `contact_angle` (rad), 3 `contact_y`,
//! 4 `contact_z`, 5 `contact_x` (m, track frame), 6 `rail_u`, 7 `wheel_t` (m, profile
//! coordinates), 8 `curv_a`, 9 `curv_b` (1/m, Hertz curvature sums), 10 `hertz_a1`,
//! 11 `hertz_b1` (m N^-1/3: semi-axes `a = a1 N^(1/3)`, `b = b1 N^(1/3)`), 12 `hertz_k`
//! (N m^-3/2: `N = K δ^(3/2)`). A region without a candidate copies its wheel's touching
//! point and has `gap = GAP_NONE`, so interpolation never meets a NaN.
//!
//! Between nodes every field is interpolated linearly ([`GeometryTable::interp`]): monotone,
//! so it never overshoots at the jump into flange contact; outside the grid it clamps.

use super::contact::{ContactPoint, ContactSolution, GeometryError, ProfilePair, GAP_NONE};

/// Number of global fields before the slots.
pub const N_GLOBAL: usize = 10;
/// Quantities per slot.
pub const N_SLOT: usize = 13;
/// Fields per node.
pub const N_FIELDS: usize = N_GLOBAL + 4 * N_SLOT;

pub const ROLL: usize = 0;
pub const Z: usize = 1;
pub const R_LEFT: usize = 2;
pub const R_RIGHT: usize = 3;
pub const DELTA_LEFT: usize = 4;
pub const DELTA_RIGHT: usize = 5;
pub const Y_LEFT: usize = 6;
pub const Y_RIGHT: usize = 7;
pub const ZC_LEFT: usize = 8;
pub const ZC_RIGHT: usize = 9;

/// Slot quantity indices.
pub mod q {
    pub const GAP: usize = 0;
    pub const ROLLING_RADIUS: usize = 1;
    pub const CONTACT_ANGLE: usize = 2;
    pub const CONTACT_Y: usize = 3;
    pub const CONTACT_Z: usize = 4;
    pub const CONTACT_X: usize = 5;
    pub const RAIL_U: usize = 6;
    pub const WHEEL_T: usize = 7;
    pub const CURV_A: usize = 8;
    pub const CURV_B: usize = 9;
    pub const HERTZ_A1: usize = 10;
    pub const HERTZ_B1: usize = 11;
    pub const HERTZ_K: usize = 12;
    pub const NAMES: [&str; super::N_SLOT] = [
        "gap",
        "rolling_radius",
        "contact_angle",
        "contact_y",
        "contact_z",
        "contact_x",
        "rail_u",
        "wheel_t",
        "curv_a",
        "curv_b",
        "hertz_a1",
        "hertz_b1",
        "hertz_k",
    ];
}

/// Field index of quantity `quantity` of `wheel` (0 left, 1 right), `region` (0 tread, 1 flange).
pub const fn slot(wheel: usize, region: usize, quantity: usize) -> usize {
    N_GLOBAL + (2 * wheel + region) * N_SLOT + quantity
}

/// Column names in field order (the CSV header).
pub fn field_names() -> Vec<String> {
    let mut v: Vec<String> =
        ["roll", "z", "r_left", "r_right", "delta_left", "delta_right", "y_left", "y_right", "zc_left", "zc_right"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    for wheel in ["left", "right"] {
        for region in ["tread", "flange"] {
            for n in q::NAMES {
                v.push(format!("{wheel}_{region}_{n}"));
            }
        }
    }
    v
}

/// Uniform-grid contact-geometry table of one profile pair (layout in the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryTable {
    /// `y` of node 0 (m).
    pub y0: f64,
    /// Node spacing (m).
    pub dy: f64,
    /// Number of nodes.
    pub n: usize,
    /// Yaw at which the table was built (rad).
    pub yaw: f64,
    /// `n * N_FIELDS` values, node-major.
    pub fields: Vec<f64>,
}

impl GeometryTable {
    /// Builds the table over `[-y_max, y_max]` at spacing `dy` (both m) and yaw `yaw` (rad),
    /// sweeping outwards from the centre so that each roll iteration starts from its neighbour.
    pub fn build(pair: &ProfilePair, y_max: f64, dy: f64, yaw: f64) -> Result<Self, GeometryError> {
        if !(dy > 0.0 && dy.is_finite()) {
            return Err(GeometryError::Param { field: "dy", value: dy, allowed: "finite and > 0 m".into() });
        }
        if !(y_max > 0.0 && y_max <= 0.03) {
            return Err(GeometryError::Param { field: "y_max", value: y_max, allowed: "in (0, 0.03] m".into() });
        }
        let half = (y_max / dy).round() as usize;
        let n = 2 * half + 1;
        let y0 = -(half as f64) * dy;
        let mut fields = vec![0.0; n * N_FIELDS];
        let centre = pair.solve(0.0, yaw, 0.0)?;
        write_node(pair, &centre, &mut fields[half * N_FIELDS..(half + 1) * N_FIELDS]);
        // The two half-sweeps are independent: run them on two threads. Node j of a sweep
        // lies j·dy from the centre, written into its own slice of the table.
        let sweep = |dir: i64, out: &mut [f64]| -> Result<(), GeometryError> {
            let mut guess = centre.roll;
            for (j, node) in out.chunks_mut(N_FIELDS).enumerate() {
                let k = half as i64 + dir * (j as i64 + 1);
                let s = pair.solve(y0 + k as f64 * dy, yaw, guess)?;
                guess = s.roll;
                write_node(pair, &s, node);
            }
            Ok(())
        };
        let (below, rest) = fields.split_at_mut(half * N_FIELDS);
        let above = &mut rest[N_FIELDS..];
        let mut left = vec![0.0; half * N_FIELDS];
        let (r_above, r_below) = rayon::join(|| sweep(1, above), || sweep(-1, &mut left));
        r_above?;
        r_below?;
        // The negative sweep ran outwards from the centre: node j is table node half − 1 − j.
        for (j, node) in left.chunks(N_FIELDS).enumerate() {
            let k = half - 1 - j;
            below[k * N_FIELDS..(k + 1) * N_FIELDS].copy_from_slice(node);
        }
        Ok(Self { y0, dy, n, yaw, fields })
    }

    /// Field `f` at `y`: linear interpolation on the uniform grid, clamped at the ends.
    /// This is THE lookup the kernels mirror: no search, two loads, one blend.
    #[inline]
    pub fn interp(&self, f: usize, y: f64) -> f64 {
        let x = ((y - self.y0) / self.dy).clamp(0.0, (self.n - 1) as f64);
        let k = (x as usize).min(self.n - 2);
        let w = x - k as f64;
        let lo = self.fields[k * N_FIELDS + f];
        let hi = self.fields[(k + 1) * N_FIELDS + f];
        lo + (hi - lo) * w
    }

    /// `y` of node `k`.
    pub fn node_y(&self, k: usize) -> f64 {
        self.y0 + k as f64 * self.dy
    }

    /// Field `f` at node `k`.
    pub fn at(&self, k: usize, f: usize) -> f64 {
        self.fields[k * N_FIELDS + f]
    }

    /// Rolling-radius difference `r_L − r_R` (m) at `y`.
    pub fn delta_r(&self, y: f64) -> f64 {
        self.interp(R_LEFT, y) - self.interp(R_RIGHT, y)
    }

    /// CSV text: header `y` + [`field_names`], one row per node, SI units.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("y,");
        s.push_str(&field_names().join(","));
        s.push('\n');
        for k in 0..self.n {
            s.push_str(&format!("{:e}", self.node_y(k)));
            for f in 0..N_FIELDS {
                s.push_str(&format!(",{:e}", self.at(k, f)));
            }
            s.push('\n');
        }
        s
    }
}

fn write_slot(pair: &ProfilePair, p: &ContactPoint, gap: f64, out: &mut [f64]) {
    out[q::GAP] = gap;
    out[q::ROLLING_RADIUS] = p.rolling_radius;
    out[q::CONTACT_ANGLE] = p.contact_angle;
    out[q::CONTACT_Y] = p.track.y;
    out[q::CONTACT_Z] = p.track.z;
    out[q::CONTACT_X] = p.track.x;
    out[q::RAIL_U] = p.rail_u;
    out[q::WHEEL_T] = p.wheel_t;
    out[q::CURV_A] = p.curv_a;
    out[q::CURV_B] = p.curv_b;
    let (a1, b1, k) = match p.hertz(&pair.params) {
        Some(h) => {
            let e = h.at_load(1.0).expect("unit load is valid");
            (e.a, e.b, h.stiffness())
        }
        None => (f64::NAN, f64::NAN, f64::NAN),
    };
    out[q::HERTZ_A1] = a1;
    out[q::HERTZ_B1] = b1;
    out[q::HERTZ_K] = k;
}

/// Writes one node's fields from a solution.
pub fn write_node(pair: &ProfilePair, s: &ContactSolution, out: &mut [f64]) {
    out[ROLL] = s.roll;
    out[Z] = s.z;
    for (i, w) in [&s.left, &s.right].into_iter().enumerate() {
        let a = w.active();
        out[R_LEFT + i] = a.rolling_radius;
        out[DELTA_LEFT + i] = a.contact_angle;
        out[Y_LEFT + i] = a.track.y;
        out[ZC_LEFT + i] = a.track.z;
        for (region, c) in [&w.tread, &w.flange].into_iter().enumerate() {
            let base = slot(i, region, 0);
            match c {
                Some(p) => write_slot(pair, p, p.gap, &mut out[base..base + N_SLOT]),
                None => write_slot(pair, a, GAP_NONE, &mut out[base..base + N_SLOT]),
            }
        }
    }
}
