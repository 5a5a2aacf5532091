//! The batch layout shared by every backend: the structure-of-arrays inputs ([`Batch`]),
//! the per-lane run state stored between step blocks, and the kernel's plain-array
//! outputs ([`RunBuffers`]). It sits below both the step loop (`crate::sim`) and the
//! evaluator (`crate::batch`), so neither imports the other's internals.
//!
//! Field indices are generated from one list each (`model_fields!` in
//! `crate::dynamics::model` for the model constants, [`state`] here for the lane state);
//! [`wgsl_constants`] prints the same indices for the shaders, so the two cannot drift.

pub mod tables;

use crate::contact::fastsim::Grid;
use crate::dynamics::model::{ModelField, MODEL_FIELDS};
use crate::dynamics::{ModelScalars, State, PHI, Z};
use crate::objectives::signal::SafetySettings;
use crate::track::TrackRealisation;
pub use tables::{hermite_sample, TableDesc, TrackTables, TABLES_PER_TRACK};

/// Host-side description of one lane before it is written into a [`Batch`].
#[derive(Clone, Debug)]
pub struct LaneSetup {
    pub model: ModelScalars,
    /// Realisation index into [`Batch::tables`].
    pub track: usize,
    /// Evaluation window [n0, n1) and the last step + 1 (the run continues past the window
    /// by a tail so the zero-phase shift-force filter has no edge effect inside it).
    pub n0: u64,
    pub n1: u64,
    pub n_end: u64,
    pub initial: State<f64>,
    /// The bogie model's trailing wheelset and frame (positions then rates) at t = 0
    /// (zero in the wheelset model).
    pub trailing: State<f64>,
    pub frame: [f64; 10],
    pub safety_limit: f64,
}

/// Rows of [`Batch::initial`]: the (leading) wheelset's 10, the trailing wheelset's 10 and
/// the frame's 10 (the state fields `Q..V+5`, then `Q_TRAIL..FRAME_V+5`).
pub const INITIAL_ROWS: usize = 30;

/// The state field of initial row k.
pub const fn initial_field(k: usize) -> usize {
    if k < 10 {
        state::Q + k
    } else {
        state::Q_TRAIL + (k - 10)
    }
}

impl LaneSetup {
    /// Window from run-in and evaluated length (m) at the lane's speed; the initial state
    /// at static equilibrium on the rails' actual heights, displaced by `offset` = (y, z, φ)
    /// (m, m, rad; zero but for `integration.initial_lateral`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: ModelScalars,
        track: &TrackRealisation,
        track_index: usize,
        run_in: f64,
        length: f64,
        dt: f64,
        tail: f64,
        safety_limit: f64,
        offset: [f64; 3],
    ) -> Self {
        let (n0, n1, n_end) = window_steps(model.speed, run_in, length, dt, tail);
        // A wheelset at arc position s, on the rails' heights there.
        let at = |s: f64| {
            let (zl, _) = track.z[0].eval(s);
            let (zr, _) = track.z[1].eval(s);
            let mut w = State::<f64>::zero();
            w.q[Z] = 0.5 * (zl + zr);
            w.q[PHI] = (zl - zr) / (2.0 * model.a0) + offset[2];
            w.q[crate::dynamics::Y] = offset[0];
            w.q[Z] += offset[1];
            w
        };
        let initial = at(0.0);
        let (mut trailing, mut frame) = (State::<f64>::zero(), [0.0; 10]);
        if model.wheelsets == 2.0 {
            // The trailing wheelset a wheelbase behind (on the table's first value where
            // that lies before its start); the frame in its static equilibrium on the two
            // wheelsets and the secondary: pitched so that both boxes of a side deflect
            // alike, its height and roll the primary's and the secondary's stiffness-weighted
            // balance between the wheelsets' mean and the carbody.
            use crate::dynamics::bogie::{FRAME_PITCH, FRAME_ROLL, FRAME_Y, FRAME_Z};
            trailing = at(-2.0 * model.semi_wheelbase);
            let (kz, kr) = (2.0 * model.kz2, 2.0 * model.arm2 * model.kz2);
            frame[FRAME_Y] = offset[0];
            frame[FRAME_Z] = kz * 0.5 * (initial.q[Z] + trailing.q[Z]) / (kz + model.sec_kz2);
            frame[FRAME_ROLL] = kr * 0.5 * (initial.q[PHI] + trailing.q[PHI]) / (kr + model.sec_arm2 * model.sec_kz2);
            frame[FRAME_PITCH] = (trailing.q[Z] - initial.q[Z]) / (2.0 * model.semi_wheelbase);
        }
        LaneSetup { model, track: track_index, n0, n1, n_end, initial, trailing, frame, safety_limit }
    }
}

/// The window [n0, n1) and the end n_end (steps) of a run at `speed` (m/s): run-in and
/// evaluated length in m, the filter tail in s.
pub fn window_steps(speed: f64, run_in: f64, length: f64, dt: f64, tail: f64) -> (u64, u64, u64) {
    let n0 = (run_in / speed / dt).round() as u64;
    let n1 = (((run_in + length) / speed / dt).round() as u64).max(n0 + 1);
    (n0, n1, n1 + (tail / dt).ceil() as u64)
}

/// N candidates in structure-of-arrays form, lanes sorted by run length.
///
/// Memory layout (every per-lane `Vec` has `padded` entries, `padded` a multiple of
/// `width`; lane i is the i-th lane in *sorted* order, `order[i]` its input index):
/// - `model[k * padded + i]`: model constant k (`ModelField` order) of lane i;
/// - `initial[c * padded + i]`: initial state component c, c = 0..5 the positions
///   (x, y, z, ψ, φ), c = 5..10 their rates; c = 10..30 the bogie model's trailing
///   wheelset and frame ([`INITIAL_ROWS`], [`initial_field`]);
/// - `n0[i]`, `n1[i]`, `n_end[i]`: window and end in steps;
/// - `track[i]`: realisation index r into `tables` (its tables are 3r, 3r+1, 3r+2);
/// - `rec_offset[i] .. rec_offset[i + 1]`: lane i's shift-force records in
///   [`RunBuffers::records`] (`n_end[i] / record_every` block means; in the bogie model
///   the leading wheelset's, then as many of the trailing one's);
/// - lanes `len..padded` are padding: copies of the last lane, masked out of results.
///
/// Lanes are sorted by `n_end`, longest first (stable), so that the lanes of a chunk
/// [c·width, (c+1)·width) finish together; results go back to input order through `order`.
#[derive(Clone, Debug)]
pub struct Batch {
    pub len: usize,
    pub padded: usize,
    pub width: usize,
    pub model: Vec<f64>,
    pub initial: Vec<f64>,
    pub n0: Vec<u64>,
    pub n1: Vec<u64>,
    pub n_end: Vec<u64>,
    pub track: Vec<u32>,
    pub safety_limit: Vec<f64>,
    pub rec_offset: Vec<usize>,
    pub tables: TrackTables,
    pub dt: f64,
    pub record_every: u64,
    pub grid: Grid,
    pub safety: SafetySettings,
    /// `order[i]`: input index of (sorted) lane i, for i < len.
    pub order: Vec<usize>,
    /// The bogie model (`ModelField::wheelsets` = 2 in every lane; one model per batch):
    /// the step loop runs both wheelsets and the frame, and each lane's records hold the
    /// leading wheelset's ΣY blocks followed by the trailing one's.
    pub bogie: bool,
    /// Whether some lane has a damper with series stiffness (a Maxwell element): only then
    /// does the step loop integrate the dampers' states (`dynamics::State::d`; a uniform
    /// branch, so a batch of rigid dampers runs as before).
    pub maxwell: bool,
    /// The `profile` geometry's contact table, shared by every lane (None: paper or
    /// conicity geometry). One per batch: `crate::batch::build` refuses a mix.
    pub profile: Option<std::sync::Arc<crate::dynamics::ProfileTable>>,
}

impl Batch {
    /// Lays `lanes` out for lane width `width`: sorted by run length, padded with copies
    /// of the last (shortest) lane.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        lanes: &[LaneSetup],
        tables: TrackTables,
        width: usize,
        dt: f64,
        record_every: u64,
        grid: Grid,
        safety: SafetySettings,
    ) -> Batch {
        assert!(!lanes.is_empty(), "a batch needs at least one lane");
        assert!(width >= 1 && record_every >= 1);
        let len = lanes.len();
        let padded = len.div_ceil(width) * width;
        let mut order: Vec<usize> = (0..len).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(lanes[i].n_end));
        let lane = |i: usize| &lanes[order[i.min(len - 1)]];
        let bogie = lanes[0].model.wheelsets == 2.0;
        assert!(
            lanes.iter().all(|l| (l.model.wheelsets == 2.0) == bogie),
            "one vehicle model per batch (the batch builder refuses a mix)"
        );
        let maxwell = lanes.iter().any(|l| l.model.maxwell_rates().iter().any(|&r| r > 0.0));
        let mut model = vec![0.0; MODEL_FIELDS * padded];
        let mut initial = vec![0.0; INITIAL_ROWS * padded];
        for i in 0..padded {
            let l = lane(i);
            l.model.write_soa(&mut model, padded, i);
            for c in 0..5 {
                initial[c * padded + i] = l.initial.q[c];
                initial[(5 + c) * padded + i] = l.initial.v[c];
                initial[(10 + c) * padded + i] = l.trailing.q[c];
                initial[(15 + c) * padded + i] = l.trailing.v[c];
            }
            for c in 0..10 {
                initial[(20 + c) * padded + i] = l.frame[c];
            }
        }
        let n_end: Vec<u64> = (0..padded).map(|i| lane(i).n_end).collect();
        let mut rec_offset = Vec::with_capacity(padded + 1);
        let mut off = 0usize;
        let records_per_block = if bogie { 2 } else { 1 };
        for &n in &n_end {
            rec_offset.push(off);
            off += records_per_block * (n / record_every) as usize;
        }
        rec_offset.push(off);
        Batch {
            len,
            padded,
            width,
            model,
            initial,
            n0: (0..padded).map(|i| lane(i).n0).collect(),
            n1: (0..padded).map(|i| lane(i).n1).collect(),
            n_end,
            track: (0..padded).map(|i| lane(i).track as u32).collect(),
            safety_limit: (0..padded).map(|i| lane(i).safety_limit).collect(),
            rec_offset,
            tables,
            dt,
            record_every,
            grid,
            safety,
            order,
            bogie,
            maxwell,
            profile: None,
        }
    }

    pub fn chunks(&self) -> usize {
        self.padded / self.width
    }

    /// Model constant `f` of lane i.
    #[inline(always)]
    pub fn model_field(&self, f: ModelField, i: usize) -> f64 {
        self.model[f as usize * self.padded + i]
    }

    /// Candidate-steps of the real (unpadded) lanes: the work of the batch.
    pub fn total_steps(&self) -> u64 {
        self.n_end[..self.len].iter().sum()
    }
}

/// The lane state kept between step blocks, one f64 per field and lane (f32 lanes round
/// trip through f64 exactly, so a resumed run gives the bits of an uninterrupted one).
pub mod state {
    /// Positions q[c] at `Q + c`, rates v[c] at `V + c`, c = 0..5 (x, y, z, ψ, φ).
    pub const Q: usize = 0;
    pub const V: usize = 5;
    /// Objective sums (Kahan sums with their compensations) and extrema over the window.
    pub const WEAR_SQ: usize = 10;
    pub const WEAR_C: usize = 11;
    pub const ACCEL_SQ: usize = 12;
    pub const ACCEL_C: usize = 13;
    pub const MAX_ABS_Y: usize = 14;
    pub const FLANGE_STEPS: usize = 15;
    pub const PEAK_FLANGE: usize = 16;
    /// Largest filtered Y/Q over the window (either wheel), and the two wheels' filter
    /// states (`sim::run`: a first-order low-pass standing for EN 14363's 2 m mean).
    pub const MAX_YQ: usize = 17;
    pub const YQ_F: usize = 18;
    /// ΣY summed over the current record block.
    pub const SY_BLOCK: usize = 20;
    /// The bogie model's further state (issue 19; untouched in the wheelset model): the
    /// trailing wheelset's positions and rates (x, y, z, ψ, φ), the frame's (y, z, roll,
    /// pitch, yaw, `dynamics::bogie`), the trailing wheelset's wear sum, Y/Q filters and
    /// ΣY block, and per body (leading and trailing wheelset, frame) the Kahan sums of
    /// y and ψ over the window and the largest |y| and |ψ| (`BODY + 6 b + BODY_*`).
    pub const Q_TRAIL: usize = 21;
    pub const V_TRAIL: usize = 26;
    pub const FRAME_Q: usize = 31;
    pub const FRAME_V: usize = 36;
    pub const WEAR_SQ_TRAIL: usize = 41;
    pub const WEAR_C_TRAIL: usize = 42;
    pub const YQ_F_TRAIL: usize = 43;
    pub const SY_BLOCK_TRAIL: usize = 45;
    pub const BODY: usize = 46;
    /// Offsets within a body's six fields.
    pub const BODY_Y_SUM: usize = 0;
    pub const BODY_Y_C: usize = 1;
    pub const BODY_YAW_SUM: usize = 2;
    pub const BODY_YAW_C: usize = 3;
    pub const BODY_MAX_Y: usize = 4;
    pub const BODY_MAX_YAW: usize = 5;
    /// The flange's part of the wear sums (`Outputs::flange_wear`), Kahan sums of
    /// ½ Σ T_f² over the window: the leading (or only) wheelset's and the trailing one's.
    pub const FLANGE_WEAR_SQ: usize = 64;
    pub const FLANGE_WEAR_C: usize = 65;
    pub const FLANGE_WEAR_SQ_TRAIL: usize = 66;
    pub const FLANGE_WEAR_C_TRAIL: usize = 67;
    /// The primary dampers' Maxwell states (`dynamics::State::d`, five per wheelset):
    /// the leading (or only) wheelset's and the trailing one's.
    pub const DAMPER: usize = 68;
    pub const DAMPER_TRAIL: usize = 73;
    /// Number of state fields.
    pub const FIELDS: usize = 78;
    /// The fields by group (WGSL name `S_<GROUP>`, first index, count): what the shaders'
    /// state rows are generated from (`super::wgsl_constants`), in index order.
    pub const ROWS: [(&str, usize, usize); 28] = [
        ("Q", Q, 5),
        ("V", V, 5),
        ("WEAR_SQ", WEAR_SQ, 1),
        ("WEAR_C", WEAR_C, 1),
        ("ACCEL_SQ", ACCEL_SQ, 1),
        ("ACCEL_C", ACCEL_C, 1),
        ("MAX_ABS_Y", MAX_ABS_Y, 1),
        ("FLANGE_STEPS", FLANGE_STEPS, 1),
        ("PEAK_FLANGE", PEAK_FLANGE, 1),
        ("MAX_YQ", MAX_YQ, 1),
        ("YQ_F", YQ_F, 2),
        ("SY_BLOCK", SY_BLOCK, 1),
        ("Q_TRAIL", Q_TRAIL, 5),
        ("V_TRAIL", V_TRAIL, 5),
        ("FRAME_Q", FRAME_Q, 5),
        ("FRAME_V", FRAME_V, 5),
        ("WEAR_SQ_TRAIL", WEAR_SQ_TRAIL, 1),
        ("WEAR_C_TRAIL", WEAR_C_TRAIL, 1),
        ("YQ_F_TRAIL", YQ_F_TRAIL, 2),
        ("SY_BLOCK_TRAIL", SY_BLOCK_TRAIL, 1),
        ("BODY", BODY, 18),
        ("FLANGE_WEAR_SQ", FLANGE_WEAR_SQ, 1),
        ("FLANGE_WEAR_C", FLANGE_WEAR_C, 1),
        ("FLANGE_WEAR_SQ_TRAIL", FLANGE_WEAR_SQ_TRAIL, 1),
        ("FLANGE_WEAR_C_TRAIL", FLANGE_WEAR_C_TRAIL, 1),
        ("DAMPER", DAMPER, 5),
        ("DAMPER_TRAIL", DAMPER_TRAIL, 5),
        // Not a field of the CPU state: the device keeps the failing value in the row after
        // the last field (the CPU keeps it in `RunBuffers::fail_value`).
        ("FAIL_VALUE", FIELDS, 1),
    ];
    /// Names in index order (for the WGSL mirror).
    pub const NAMES: [&str; FIELDS] = [
        "q_x",
        "q_y",
        "q_z",
        "q_psi",
        "q_phi",
        "v_x",
        "v_y",
        "v_z",
        "v_psi",
        "v_phi",
        "wear_sq",
        "wear_c",
        "accel_sq",
        "accel_c",
        "max_abs_y",
        "flange_steps",
        "peak_flange",
        "max_yq",
        "yq_f_left",
        "yq_f_right",
        "sy_block",
        "q_trail_x",
        "q_trail_y",
        "q_trail_z",
        "q_trail_psi",
        "q_trail_phi",
        "v_trail_x",
        "v_trail_y",
        "v_trail_z",
        "v_trail_psi",
        "v_trail_phi",
        "frame_q_y",
        "frame_q_z",
        "frame_q_roll",
        "frame_q_pitch",
        "frame_q_yaw",
        "frame_v_y",
        "frame_v_z",
        "frame_v_roll",
        "frame_v_pitch",
        "frame_v_yaw",
        "wear_sq_trail",
        "wear_c_trail",
        "yq_f_trail_left",
        "yq_f_trail_right",
        "sy_block_trail",
        "body_lead_y_sum",
        "body_lead_y_c",
        "body_lead_yaw_sum",
        "body_lead_yaw_c",
        "body_lead_max_y",
        "body_lead_max_yaw",
        "body_trail_y_sum",
        "body_trail_y_c",
        "body_trail_yaw_sum",
        "body_trail_yaw_c",
        "body_trail_max_y",
        "body_trail_max_yaw",
        "body_frame_y_sum",
        "body_frame_y_c",
        "body_frame_yaw_sum",
        "body_frame_yaw_c",
        "body_frame_max_y",
        "body_frame_max_yaw",
        "flange_wear_sq",
        "flange_wear_c",
        "flange_wear_sq_trail",
        "flange_wear_c_trail",
        "damper_x",
        "damper_y",
        "damper_z",
        "damper_phi",
        "damper_psi",
        "damper_trail_x",
        "damper_trail_y",
        "damper_trail_z",
        "damper_trail_phi",
        "damper_trail_psi",
    ];
}

/// How a lane failed (the kernel writes the integer; the host writes the message).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum FailCode {
    Ok = 0,
    /// Non-finite state component x, y, z, ψ, φ (codes 1..=5).
    NonFiniteX = 1,
    NonFiniteY = 2,
    NonFiniteZ = 3,
    NonFinitePsi = 4,
    NonFinitePhi = 5,
    /// Flange overlap beyond the derailment limit, left or right wheel (value: the overlap, m).
    DerailedLeft = 6,
    DerailedRight = 7,
    /// Filtered Y/Q beyond Nadal's limit at the flange angle in the window, left or right
    /// wheel (value: that Y/Q; profile geometry only).
    NadalLeft = 8,
    NadalRight = 9,
}

/// A stored fail code is a [`FailCode`] plus `BODY_CODE` × the body that failed: 0 the
/// (leading) wheelset, 1 the bogie's trailing wheelset, 2 its frame.
pub const BODY_CODE: u32 = 16;

/// The bodies a fail code names, as a user reads them (the wheelset model's only body
/// goes unnamed).
const BODY_NAMES: [&str; 3] = ["leading wheelset", "trailing wheelset", "frame"];

impl FailCode {
    /// The failure and the body (see [`BODY_CODE`]) of a stored code.
    pub fn split(c: u32) -> (FailCode, usize) {
        (FailCode::from_u32(c % BODY_CODE), (c / BODY_CODE) as usize)
    }

    /// The message of stored code `c` in a model with `bogie` bodies (see
    /// [`FailCode::message`]): the bogie's name the body.
    pub fn stored_message(c: u32, bogie: bool, value: f64, limit: f64, nadal: f64) -> String {
        let (code, body) = FailCode::split(c);
        if !bogie {
            return code.message(value, limit, nadal);
        }
        if body == 2 {
            if let Some(i) = (code as usize).checked_sub(1).filter(|&i| i < 5) {
                let name = crate::dynamics::bogie::FRAME_COORDINATES[i];
                return format!("diverged: non-finite frame {name} (state blew up; try a smaller dt)");
            }
        }
        format!("{}: {}", BODY_NAMES[body.min(2)], code.message(value, limit, nadal))
    }

    pub fn from_u32(c: u32) -> FailCode {
        match c {
            0 => FailCode::Ok,
            1 => FailCode::NonFiniteX,
            2 => FailCode::NonFiniteY,
            3 => FailCode::NonFiniteZ,
            4 => FailCode::NonFinitePsi,
            5 => FailCode::NonFinitePhi,
            6 => FailCode::DerailedLeft,
            7 => FailCode::DerailedRight,
            8 => FailCode::NadalLeft,
            _ => FailCode::NadalRight,
        }
    }

    /// The message a user reads; `value` is the failing value, `limit` the lane's
    /// derailment overlap (m), `nadal` its Nadal limit.
    pub fn message(self, value: f64, limit: f64, nadal: f64) -> String {
        let names = ["x", "y", "z", "psi", "phi"];
        match self {
            FailCode::Ok => "ok".into(),
            FailCode::DerailedLeft | FailCode::DerailedRight => {
                let side = if self == FailCode::DerailedLeft { "left" } else { "right" };
                format!(
                    "derailed: {side} flange overlap {:.1} mm beyond the gap exceeds the {:.1} mm limit",
                    value * 1e3,
                    limit * 1e3
                )
            }
            FailCode::NadalLeft | FailCode::NadalRight => {
                let side = if self == FailCode::NadalLeft { "left" } else { "right" };
                format!("derailment risk: {side} wheel Y/Q {value:.3} (2 m mean) exceeds Nadal's limit {nadal:.3}")
            }
            c => format!("diverged: non-finite {} (state blew up; try a smaller dt)", names[c as usize - 1]),
        }
    }
}

/// The mutable side of a run: lane state between step blocks and the kernel's outputs,
/// all plain arrays in sorted-lane order.
///
/// - `state[(c · FIELDS + k) · width + l]`: state field k of lane l of chunk c (chunk-major,
///   so each chunk's state is one contiguous slice; with one chunk this is field-major);
/// - `fail_code[i]` ([`FailCode`] as u32), `fail_value[i]`, `fail_step[i]`;
/// - `records[rec_offset[i] ..]`: lane i's shift-force block means, written by index.
#[derive(Clone, Debug)]
pub struct RunBuffers {
    pub width: usize,
    pub state: Vec<f64>,
    pub fail_code: Vec<u32>,
    pub fail_value: Vec<f64>,
    pub fail_step: Vec<u64>,
    pub records: Vec<f64>,
}

/// One chunk's view of [`RunBuffers`].
pub struct ChunkBuffers<'a> {
    pub state: &'a mut [f64],
    pub fail_code: &'a mut [u32],
    pub fail_value: &'a mut [f64],
    pub fail_step: &'a mut [u64],
    /// Records of the chunk's lanes; lane i's start at `batch.rec_offset[i] - rec_base`.
    pub records: &'a mut [f64],
    pub rec_base: usize,
}

impl RunBuffers {
    /// The state at t = 0 (initial conditions, zero sums) of every lane of `batch`.
    pub fn new(batch: &Batch) -> RunBuffers {
        let (w, pad) = (batch.width, batch.padded);
        let mut st = vec![0.0; state::FIELDS * pad];
        for i in 0..pad {
            let (c, l) = (i / w, i % w);
            for k in 0..INITIAL_ROWS {
                st[(c * state::FIELDS + initial_field(k)) * w + l] = batch.initial[k * pad + i];
            }
        }
        RunBuffers {
            width: w,
            state: st,
            fail_code: vec![0; pad],
            fail_value: vec![0.0; pad],
            fail_step: vec![0; pad],
            records: vec![0.0; batch.rec_offset[pad]],
        }
    }

    /// State field k of (sorted) lane i.
    pub fn get(&self, k: usize, i: usize) -> f64 {
        let (c, l) = (i / self.width, i % self.width);
        self.state[(c * state::FIELDS + k) * self.width + l]
    }

    /// Disjoint per-chunk views, in chunk order.
    pub fn chunks_mut<'a>(&'a mut self, batch: &Batch) -> Vec<ChunkBuffers<'a>> {
        let w = batch.width;
        let mut out = Vec::with_capacity(batch.chunks());
        let (mut st, mut fc, mut fv, mut fs, mut rec) = (
            &mut self.state[..],
            &mut self.fail_code[..],
            &mut self.fail_value[..],
            &mut self.fail_step[..],
            &mut self.records[..],
        );
        for c in 0..batch.chunks() {
            let rec_base = batch.rec_offset[c * w];
            let rec_len = batch.rec_offset[(c + 1) * w] - rec_base;
            let (a, st_rest) = std::mem::take(&mut st).split_at_mut(state::FIELDS * w);
            let (b, fc_rest) = std::mem::take(&mut fc).split_at_mut(w);
            let (d, fv_rest) = std::mem::take(&mut fv).split_at_mut(w);
            let (e, fs_rest) = std::mem::take(&mut fs).split_at_mut(w);
            let (f, rec_rest) = std::mem::take(&mut rec).split_at_mut(rec_len);
            out.push(ChunkBuffers { state: a, fail_code: b, fail_value: d, fail_step: e, records: f, rec_base });
            st = st_rest;
            fc = fc_rest;
            fv = fv_rest;
            fs = fs_rest;
            rec = rec_rest;
        }
        out
    }
}

/// WGSL declarations of every generated index: model fields (`MF_<NAME>`), the lane
/// state's rows (`S_<GROUP>` from [`state::ROWS`], and `STATE_ROWS`), their counts and the
/// fail codes, for prepending to the shaders.
pub fn wgsl_constants() -> String {
    use std::fmt::Write;
    let mut s = String::from("// Generated by bogieopt::layout::wgsl_constants(); do not edit.\n");
    for (k, name) in ModelScalars::FIELDS.iter().enumerate() {
        let _ = writeln!(s, "const MF_{}: u32 = {k}u;", name.to_uppercase());
    }
    let _ = writeln!(s, "const MODEL_FIELDS: u32 = {MODEL_FIELDS}u;");
    for (name, first, _) in state::ROWS {
        let _ = writeln!(s, "const S_{name}: u32 = {first}u;");
    }
    let _ = writeln!(s, "const STATE_ROWS: u32 = {}u;", device_state_rows());
    for (name, code) in [
        ("OK", FailCode::Ok),
        ("NONFINITE_X", FailCode::NonFiniteX),
        ("DERAILED_LEFT", FailCode::DerailedLeft),
        ("DERAILED_RIGHT", FailCode::DerailedRight),
        ("NADAL_LEFT", FailCode::NadalLeft),
        ("NADAL_RIGHT", FailCode::NadalRight),
    ] {
        let _ = writeln!(s, "const FAIL_{name}: u32 = {}u;", code as u32);
    }
    let _ = writeln!(s, "const BODY_CODE: u32 = {BODY_CODE}u;");
    let _ = writeln!(s, "const TABLES_PER_TRACK: u32 = {TABLES_PER_TRACK}u;");
    s
}

/// Rows of the device's state buffer: the CPU state's fields, then the failing value.
pub const fn device_state_rows() -> usize {
    state::FIELDS + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_indices_follow_the_field_lists() {
        assert_eq!(ModelField::speed as usize, ModelScalars::FIELDS.iter().position(|f| *f == "speed").unwrap());
        assert_eq!(ModelField::yaw_damping as usize, MODEL_FIELDS - 1);
        assert_eq!(state::NAMES[state::SY_BLOCK], "sy_block");
        assert_eq!(state::NAMES[state::V + 4], "v_phi");
        let w = wgsl_constants();
        assert!(w.contains(&format!("const MF_SPEED: u32 = {}u;", ModelField::speed as usize)), "{w}");
        assert!(w.contains("const S_SY_BLOCK: u32 = 20u;"), "{w}");
        // The groups tile the fields in order, the device's extra row after them.
        let mut next = 0;
        for (name, first, count) in state::ROWS {
            assert_eq!(first, next, "{name}");
            assert!(state::NAMES.get(first).is_none_or(|n| n.to_uppercase().starts_with(name)), "{name}");
            next += count;
        }
        assert_eq!(next, device_state_rows());
        for c in 0..10 {
            assert_eq!(FailCode::from_u32(c) as u32, c);
        }
    }
}
