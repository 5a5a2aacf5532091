//! The WGSL kernels one at a time: FASTSIM alone, the right-hand side alone and one RK4
//! step, each run on the device for a set of problems (`kernels/twin.wgsl`), so that a test
//! can hold each kernel against its CPU twin (the `f32` lanes, or the f64 reference) without
//! a whole run's accumulated differences in between (`tests/suite/gpu_twins.rs`).
//!
//! Inputs arrive in f64 and are rounded to the precision's `real` on upload, exactly as the
//! CPU lanes round them on entry (`Lane::splat`); outputs come back as f64. The module is
//! the step module's (same prelude, same kernel files, the constant-geometry variant and
//! the one-invocation-per-candidate mapping, the wheelset model's or, for an RK4 step of
//! a bogie batch, the bogie's) with `twin.wgsl` in place of `step.wgsl`.

use super::context::{GpuContext, GpuError, Mapping, Precision};
use super::layout::{track_buffers, StepParams};
use super::runner::{compile, from_reals, read_buffer, real_bytes, reals};
use super::shaders::{self, GeometryVariant, VehicleVariant, GEOMETRY_FILES, KERNEL_FILES, MAPPING_FILES};
use crate::contact::fastsim::{CreepForces, Grid, TangentialProblem};
use crate::dynamics::bogie::BogieState;
use crate::dynamics::model::MODEL_FIELDS;
use crate::dynamics::{ModelScalars, State, TrackSample};
use crate::layout::Batch;
use wgpu::util::DeviceExt;

/// The entry file.
pub const TWIN_FILE: (&str, &str) = ("twin.wgsl", include_str!("../../../kernels/twin.wgsl"));

/// `io` rows of `twin_fastsim`: the problem's ten fields (a, b, N, ξ, η, φ, μ, L1, L2, L3)
/// in rows 0..10, then Fx, Fy, Mz from row [`FASTSIM_OUT`].
pub const FASTSIM_OUT: usize = 10;
/// Rows of a state in `io`: q, v and the Maxwell dampers' d, five each.
pub const STATE_ROWS: usize = 15;
/// `io` rows of `twin_rhs`: the track sample (z_L, z_R, z'_L, z'_R, y, y') in rows 0..6,
/// the state (q, v, d) from row [`RHS_STATE`], its derivative from row [`RHS_OUT`], then
/// the outputs of [`RhsOut`] (15 rows).
pub const RHS_STATE: usize = 6;
pub const RHS_OUT: usize = RHS_STATE + STATE_ROWS;
/// Rows of a vehicle (`Vehicle` of kernels/bogie.wgsl, a [`BogieState`]) in `io`: the
/// frame's positions and rates (5 each), then each wheelset's [`STATE_ROWS`].
pub const VEHICLE_ROWS: usize = 10 + 2 * STATE_ROWS;
/// `io` rows of `twin_rk4`: the vehicle in rows 0..40, the vehicle one step later from row
/// [`RK4_OUT`], the lane's realisation index (exact in either precision) after it.
pub const RK4_OUT: usize = VEHICLE_ROWS;

/// What the right-hand side gives besides the derivative (per wheel, left then right).
#[derive(Clone, Copy, Debug)]
pub struct RhsOut {
    pub d: State<f64>,
    pub normal: [f64; 2],
    pub creep: [CreepForces<f64>; 2],
    pub wear: [f64; 2],
    pub yq: [f64; 2],
    pub flange_force: [f64; 2],
    pub sum_y: f64,
}

/// The twin module for `precision`, `grid` and the vehicle model.
pub fn module(precision: Precision, grid: &Grid, vehicle: VehicleVariant) -> String {
    let mut s = shaders::prelude(precision, Mapping::Lane, grid, GeometryVariant::Constant, vehicle);
    s += &format!(
        "const TWIN_FASTSIM_OUT: u32 = {FASTSIM_OUT}u;\nconst TWIN_RHS_STATE: u32 = {RHS_STATE}u;\n\
         const TWIN_RHS_OUT: u32 = {RHS_OUT}u;\nconst TWIN_RK4_OUT: u32 = {RK4_OUT}u;\n\
         const TWIN_STATE_ROWS: u32 = {STATE_ROWS}u;\nconst TWIN_VEHICLE_ROWS: u32 = {VEHICLE_ROWS}u;\n"
    );
    let files = KERNEL_FILES.iter().chain([
        &GEOMETRY_FILES[GeometryVariant::Constant as usize],
        &MAPPING_FILES[Mapping::Lane as usize],
        &TWIN_FILE,
    ]);
    for (name, text) in files {
        s += &format!("\n// ---- kernels/{name} ----\n");
        s += text;
    }
    s
}

/// Lanes of `n` problems padded to whole workgroups.
fn padded(n: usize) -> usize {
    n.div_ceil(Mapping::Lane.lanes_per_group()).max(1) * Mapping::Lane.lanes_per_group()
}

/// `rows` rows of `n` lanes from `f(row, lane)`, padded (the last lane repeated).
fn rows_of(rows: usize, n: usize, f: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    let pad = padded(n);
    let mut v = vec![0.0; rows * pad];
    for r in 0..rows {
        for i in 0..pad {
            v[r * pad + i] = f(r, i.min(n - 1));
        }
    }
    v
}

fn model_soa(models: &[ModelScalars]) -> Vec<f64> {
    let pad = padded(models.len());
    let mut soa = vec![0.0; MODEL_FIELDS * pad];
    for i in 0..pad {
        models[i.min(models.len() - 1)].write_soa(&mut soa, pad, i);
    }
    soa
}

/// Runs `entry` of the `vehicle` module over `n` lanes with `io` (rows of the padded width,
/// `rows` in all) and the optional model and track buffers; returns `io` after the run.
#[allow(clippy::too_many_arguments)]
fn dispatch(
    ctx: &GpuContext,
    p: Precision,
    (grid, vehicle): (&Grid, VehicleVariant),
    entry: &str,
    n: usize,
    io: &[f64],
    model: Option<&[f64]>,
    track: Option<(&[f64], &[f64], &[u32])>,
) -> Result<Vec<f64>, GpuError> {
    ctx.check_precision(p)?;
    let d = &ctx.device;
    let pipe = compile(ctx, module(p, grid, vehicle), entry, &format!("{entry} ({})", p.name()))?;
    let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
    let init = |label: &str, contents: &[u8], usage| {
        d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    };
    let pad = padded(n);
    let sp = StepParams { padded: pad as u32, n_start: 0, n_count: 1, record_every: 1 };
    let params = init("params", bytemuck::bytes_of(&sp), wgpu::BufferUsages::UNIFORM);
    let io_buf = init("io", &reals(io, p), usage);
    let mut bound = vec![(0u32, params)];
    if let Some(m) = model {
        bound.push((1, init("model", &reals(m, p), usage)));
    }
    if let Some((consts, nodes, tables)) = track {
        bound.push((2, init("consts", &reals(consts, p), usage)));
        bound.push((3, init("nodes", &reals(nodes, p), usage)));
        bound.push((5, init("tables", bytemuck::cast_slice(tables), usage)));
    }
    bound.push((10, io_buf));
    let entries: Vec<wgpu::BindGroupEntry> =
        bound.iter().map(|(k, b)| wgpu::BindGroupEntry { binding: *k, resource: b.as_entire_binding() }).collect();
    let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(entry),
        layout: &pipe.get_bind_group_layout(0),
        entries: &entries,
    });
    let bytes = (real_bytes(p) * io.len()) as u64;
    let read = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("io read"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes: None });
        pass.set_pipeline(&pipe);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((pad / Mapping::Lane.lanes_per_group()) as u32, 1, 1);
    }
    let io_buf = &bound.last().expect("io bound").1;
    enc.copy_buffer_to_buffer(io_buf, 0, &read, 0, bytes);
    ctx.queue.submit([enc.finish()]);
    Ok(from_reals(&read_buffer(ctx, &read, bytes)?, p))
}

fn state_at(io: &[f64], row: usize, pad: usize, i: usize) -> State<f64> {
    let mut st = State::<f64>::zero();
    for c in 0..5 {
        st.q[c] = io[(row + c) * pad + i];
        st.v[c] = io[(row + 5 + c) * pad + i];
        st.d[c] = io[(row + 10 + c) * pad + i];
    }
    st
}

/// FASTSIM on the device for every problem of `probs`.
pub fn fastsim(
    ctx: &GpuContext,
    p: Precision,
    grid: &Grid,
    probs: &[TangentialProblem<f64>],
) -> Result<Vec<CreepForces<f64>>, GpuError> {
    let n = probs.len();
    let io = rows_of(FASTSIM_OUT + 3, n, |r, i| {
        let q = &probs[i];
        [q.a, q.b, q.normal, q.xi, q.eta, q.spin, q.mu, q.l1, q.l2, q.l3].get(r).copied().unwrap_or(0.0)
    });
    let out = dispatch(ctx, p, (grid, VehicleVariant::Wheelset), "twin_fastsim", n, &io, None, None)?;
    let pad = padded(n);
    let at = |r: usize, i: usize| out[(FASTSIM_OUT + r) * pad + i];
    Ok((0..n).map(|i| CreepForces { fx: at(0, i), fy: at(1, i), mz: at(2, i) }).collect())
}

/// The right-hand side on the device for lane i's model, track sample and state.
pub fn rhs(
    ctx: &GpuContext,
    p: Precision,
    grid: &Grid,
    models: &[ModelScalars],
    tracks: &[TrackSample<f64>],
    states: &[State<f64>],
) -> Result<Vec<RhsOut>, GpuError> {
    let n = models.len();
    assert!(n > 0 && tracks.len() == n && states.len() == n, "one model, track sample and state per lane");
    let io = rows_of(RHS_OUT + STATE_ROWS + 15, n, |r, i| {
        let (t, s) = (&tracks[i], &states[i]);
        match r {
            0..=5 => [t.z[0], t.z[1], t.dz[0], t.dz[1], t.y, t.dy][r],
            r if (RHS_STATE..RHS_STATE + 5).contains(&r) => s.q[r - RHS_STATE],
            r if (RHS_STATE + 5..RHS_STATE + 10).contains(&r) => s.v[r - RHS_STATE - 5],
            r if (RHS_STATE + 10..RHS_OUT).contains(&r) => s.d[r - RHS_STATE - 10],
            _ => 0.0,
        }
    });
    let out = dispatch(ctx, p, (grid, VehicleVariant::Wheelset), "twin_rhs", n, &io, Some(&model_soa(models)), None)?;
    let pad = padded(n);
    let at = |r: usize, i: usize| out[(RHS_OUT + STATE_ROWS + r) * pad + i];
    Ok((0..n)
        .map(|i| {
            let cf = |w: usize| CreepForces { fx: at(2 + 3 * w, i), fy: at(3 + 3 * w, i), mz: at(4 + 3 * w, i) };
            RhsOut {
                d: state_at(&out, RHS_OUT, pad, i),
                normal: [at(0, i), at(1, i)],
                creep: [cf(0), cf(1)],
                wear: [at(8, i), at(9, i)],
                yq: [at(10, i), at(11, i)],
                flange_force: [at(12, i), at(13, i)],
                sum_y: at(14, i),
            }
        })
        .collect())
}

/// The first RK4 step (from t = 0, its initial state, dt) of every lane of `batch` on the
/// device, in the batch's (sorted) lane order, each on its own realisation, in the batch's
/// vehicle model (the wheelset model's frame and trailing wheelset stay zero).
pub fn rk4_step(ctx: &GpuContext, p: Precision, batch: &Batch) -> Result<Vec<BogieState<f64>>, GpuError> {
    let n = batch.len;
    // `Batch::initial`'s rows: the leading wheelset's q, v (0..10), the trailing one's
    // (10..20), the frame's (20..30); a run starts its damper states at zero.
    let io = rows_of(RK4_OUT + VEHICLE_ROWS + 1, n, |r, i| {
        let initial = |k: usize| batch.initial[k * batch.padded + i];
        match r {
            0..10 => initial(20 + r),
            10..20 => initial(r - 10),
            25..35 => initial(r - 15),
            r if r == RK4_OUT + VEHICLE_ROWS => batch.track[i] as f64,
            _ => 0.0,
        }
    });
    let model = rows_of(MODEL_FIELDS, n, |k, i| batch.model[k * batch.padded + i]);
    let (consts, table_rows) = track_buffers(&batch.tables, batch.dt);
    let track = Some((&consts[..], &batch.tables.nodes[..], &table_rows[..]));
    let vehicle = VehicleVariant::of(batch.bogie);
    let out = dispatch(ctx, p, (&batch.grid, vehicle), "twin_rk4", n, &io, Some(&model), track)?;
    let pad = padded(n);
    Ok((0..n)
        .map(|i| {
            let mut v = BogieState::zero();
            for c in 0..5 {
                v.frame_q[c] = out[(RK4_OUT + c) * pad + i];
                v.frame_v[c] = out[(RK4_OUT + 5 + c) * pad + i];
            }
            v.wheelsets = [0, 1].map(|j| state_at(&out, RK4_OUT + 10 + STATE_ROWS * j, pad, i));
            v
        })
        .collect())
}
