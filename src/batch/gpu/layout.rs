//! Device buffer layout: row indices shared with the shaders (emitted into the WGSL
//! prelude by [`wgsl_constants`], so host and device cannot drift), the uniform block
//! ([`StepParams`], `#[repr(C)]` Pod, checked against the WGSL declaration in a test), and
//! the adapter that flattens a CPU [`Batch`] into the device's arrays.
//!
//! Every per-lane buffer is rows of `padded` lanes: element (row k, lane i) at
//! `k * padded + i`, so neighbouring invocations read neighbouring words (coalesced).
//! `padded` is a multiple of the mapping's candidates per workgroup; padding lanes copy the last real lane
//! and are dropped from the results.
//!
//! Device memory per candidate, `w` bytes per real (4 for f32, 8 for f64):
//! model `MODEL_FIELDS` w + state `STATE_ROWS` w (the CPU state's fields and the fail
//! value) + lanes 16 B + status 8 B + record (K / record_every) w per wheelset, plus the
//! shared track tables (3 per realisation, 2 w per node). The exact figure is
//! [`HostBuffers::device_bytes`] (`RunStats::device_bytes` after a run).

use crate::layout::{state as sf, Batch};

/// Rows of the `state` buffer (reals): the CPU lane state's fields in their order
/// (`crate::layout::state`, emitted as `S_*` into the prelude), then the failing value.
pub const STATE_ROWS: usize = crate::layout::device_state_rows();
/// The failing value's row, after the CPU state's fields.
pub const S_FAIL_VALUE: usize = sf::FIELDS;
/// Rows read back at the end: every CPU state field (every body's final state, the
/// objective sums, the filters) through the fail value, one contiguous range, each row the
/// CPU state row of the same index, so that the run's `RunBuffers` is the CPU backends'.
pub const RESULT_ROWS: std::ops::Range<usize> = sf::Q..S_FAIL_VALUE + 1;

/// Rows of the `status` buffer (u32).
pub const T_FAIL_CODE: usize = 0;
pub const T_FAIL_STEP: usize = 1;
pub const STATUS_ROWS: usize = 2;

/// Rows of the `lanes` buffer (u32).
pub const L_N0: usize = 0;
pub const L_N1: usize = 1;
pub const L_N_END: usize = 2;
pub const L_TRACK: usize = 3;
pub const LANE_ROWS: usize = 4;

/// Positions in the `consts` buffer (reals): dt, dt/6, then (s0, h) per table.
pub const C_DT: usize = 0;
pub const C_SIXTH: usize = 1;
pub const C_TABLES: usize = 2;

/// Reals before the table in the `profile` buffer: y0, 1/dy, n, flange_start.
pub const PROFILE_HEADER: usize = 4;

/// The uniform block of one dispatch (WGSL `struct StepParams` in kernels/step.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StepParams {
    /// Lanes per row.
    pub padded: u32,
    /// First step of this dispatch (a multiple of `record_every`).
    pub n_start: u32,
    /// Steps in this dispatch (a multiple of `record_every`).
    pub n_count: u32,
    /// Steps per ΣY record block.
    pub record_every: u32,
}

/// `const T_FAIL_CODE: u32 = 0u;` lines for the WGSL prelude: the device's own rows (the
/// model fields, the state rows, fail codes and TABLES_PER_TRACK come from
/// `crate::layout::wgsl_constants`).
pub fn wgsl_constants() -> String {
    let rows: [(&str, usize); 9] = [
        ("T_FAIL_CODE", T_FAIL_CODE),
        ("T_FAIL_STEP", T_FAIL_STEP),
        ("L_N0", L_N0),
        ("L_N1", L_N1),
        ("L_N_END", L_N_END),
        ("L_TRACK", L_TRACK),
        ("C_DT", C_DT),
        ("C_SIXTH", C_SIXTH),
        ("C_TABLES", C_TABLES),
    ];
    rows.iter().map(|(n, v)| format!("const {n}: u32 = {v}u;\n")).collect()
}

/// The `consts` (dt, dt/6, then (s0, h) per table) and `tables` ((offset, len) per table)
/// buffers of track tables `t` at step `dt`; the nodes are `t.nodes` as they are.
pub fn track_buffers(t: &crate::layout::TrackTables, dt: f64) -> (Vec<f64>, Vec<u32>) {
    let mut consts = vec![dt, dt / 6.0];
    let mut tables = Vec::with_capacity(2 * t.tables.len());
    for d in &t.tables {
        tables.push(d.offset as u32);
        tables.push(d.len as u32);
        consts.push(d.s0);
        consts.push(d.h);
    }
    (consts, tables)
}

/// The device arrays of one batch, in f64 (converted to f32 on upload for the f32 kernel).
#[derive(Clone, Debug)]
pub struct HostBuffers {
    /// Lanes per row (a multiple of the candidates per workgroup).
    pub padded: usize,
    /// Real lanes (the rest is padding).
    pub len: usize,
    pub model: Vec<f64>,
    pub consts: Vec<f64>,
    pub nodes: Vec<f64>,
    pub lanes: Vec<u32>,
    pub tables: Vec<u32>,
    /// Initial `state` (q, v from the batch; zero accumulators).
    pub state: Vec<f64>,
    /// Largest `n_end` over the lanes: the number of steps to run.
    pub n_max: u64,
    /// The profile geometry's buffer (binding 9): [y0, 1/dy, n, flange_start] then the
    /// table (`crate::dynamics::profile`); None for the other geometries.
    pub profile: Option<Vec<f64>>,
}

impl HostBuffers {
    /// Flattens `batch` (laid out by `crate::batch::build::build_batch` with width =
    /// the mapping's candidates per workgroup, so its padding is the device's) for the
    /// device. Step counts must fit u32 (WGSL has no 64-bit integers): 2^32 steps is 25
    /// days at 0.5 ms.
    pub fn from_batch(batch: &Batch) -> HostBuffers {
        let (len, padded) = (batch.len, batch.padded);
        let mut state = vec![0.0; STATE_ROWS * padded];
        let mut lanes = vec![0u32; LANE_ROWS * padded];
        let step32 = |n: u64| u32::try_from(n).expect("step count beyond u32 on the GPU");
        for i in 0..padded {
            // Every body's initial positions and rates (the trailing wheelset's and the
            // frame's rows are zero in the wheelset model).
            for k in 0..crate::layout::INITIAL_ROWS {
                state[crate::layout::initial_field(k) * padded + i] = batch.initial[k * padded + i];
            }
            lanes[L_N0 * padded + i] = step32(batch.n0[i]);
            lanes[L_N1 * padded + i] = step32(batch.n1[i]);
            lanes[L_N_END * padded + i] = step32(batch.n_end[i]);
            lanes[L_TRACK * padded + i] = batch.track[i];
        }
        let (consts, tables) = track_buffers(&batch.tables, batch.dt);
        let n_max = batch.n_end[..len].iter().copied().max().unwrap_or(0);
        let profile = batch.profile.as_ref().map(|t| {
            let mut v = vec![t.y0, t.inv_dy, t.n as f64, t.flange_start];
            debug_assert_eq!(v.len(), PROFILE_HEADER);
            v.extend_from_slice(&t.fields);
            v
        });
        HostBuffers {
            padded,
            len,
            model: batch.model.clone(),
            consts,
            nodes: batch.tables.nodes.clone(),
            lanes,
            tables,
            state,
            n_max,
            profile,
        }
    }

    /// Bytes of device memory for these arrays at `real_bytes` per real, with a record
    /// buffer of `record_blocks` blocks per lane.
    pub fn device_bytes(&self, real_bytes: usize, record_blocks: usize) -> usize {
        let profile = self.profile.as_ref().map_or(0, Vec::len);
        real_bytes * (self.model.len() + self.consts.len() + self.nodes.len() + self.state.len() + profile)
            + 4 * (self.lanes.len() + self.tables.len() + STATUS_ROWS * self.padded)
            + real_bytes * record_blocks * self.padded
    }
}
