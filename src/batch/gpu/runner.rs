//! The host side of the GPU backend: build the pipeline once per (precision, mapping,
//! grid, geometry, vehicle model), upload a batch, dispatch K steps at a time, read back
//! only the ΣY record blocks of each dispatch and, at the end, every state field (each
//! body's final state, the objective sums) and the failure codes; finish every lane on
//! the host with the CPU's own `sim::run::finish`.

use super::context::{GpuContext, GpuError, Mapping, Precision};
use super::layout::{self, HostBuffers, StepParams};
use super::shaders;
use crate::layout::{state as sf, Batch, RunBuffers};
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

/// Most record blocks one dispatch may produce (the record buffer's depth). With
/// record_every = 4 that caps K at 4096 steps. Large batches get fewer, so that the
/// record buffer fits the device's largest storage binding (128 MiB on many devices).
pub const MAX_BLOCKS_PER_DISPATCH: usize = 1024;

/// The record depth for `padded` lanes of `real_bytes`: [`MAX_BLOCKS_PER_DISPATCH`], or
/// fewer where the binding limit `max_binding` (bytes) requires it; at least 1.
pub fn record_depth(padded: usize, real_bytes: usize, max_binding: u64) -> usize {
    let fit = (max_binding / (padded * real_bytes) as u64) as usize;
    fit.clamp(1, MAX_BLOCKS_PER_DISPATCH)
}

/// Wall time aimed at per dispatch: short enough for progress and for display-driver
/// watchdogs (~2 s), long enough that the per-submit overhead (~0.1 ms) is negligible.
pub const TARGET_DISPATCH: Duration = Duration::from_millis(100);

/// Timings of the last [`GpuRunner::run`], for the bench and for reports.
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    pub upload: Duration,
    /// Dispatch + record readback, summed over dispatches.
    pub dispatch: Duration,
    pub final_readback: Duration,
    pub dispatches: usize,
    /// Device bytes of the batch's buffers.
    pub device_bytes: usize,
}

struct Pipeline {
    key: (Precision, Mapping, usize, usize, String, shaders::GeometryVariant, shaders::VehicleVariant),
    pipeline: wgpu::ComputePipeline,
}

/// The long-lived GPU evaluator state: device, cached pipelines.
pub struct GpuRunner {
    pub ctx: GpuContext,
    pipelines: Vec<Pipeline>,
    pub stats: RunStats,
    /// Record blocks per dispatch instead of the adaptive choice (tests, benches).
    pub fixed_blocks: Option<usize>,
    /// Candidate-to-invocation mapping ([`Mapping::Lane`] by default).
    pub mapping: Mapping,
}

/// Device buffers of one batch.
struct Buffers {
    params: wgpu::Buffer,
    state: wgpu::Buffer,
    status: wgpu::Buffer,
    record: wgpu::Buffer,
    record_read: wgpu::Buffer,
    result_read: wgpu::Buffer,
    status_read: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

pub(super) fn reals(v: &[f64], p: Precision) -> Vec<u8> {
    match p {
        Precision::F64 => bytemuck::cast_slice(v).to_vec(),
        Precision::F32 => {
            let f: Vec<f32> = v.iter().map(|&x| x as f32).collect();
            bytemuck::cast_slice(&f).to_vec()
        }
    }
}

pub(super) fn from_reals(b: &[u8], p: Precision) -> Vec<f64> {
    match p {
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, f64>(b),
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, f32>(b).into_iter().map(|x| x as f64).collect(),
    }
}

pub(super) fn real_bytes(p: Precision) -> usize {
    match p {
        Precision::F32 => 4,
        Precision::F64 => 8,
    }
}

impl GpuRunner {
    pub fn new(ctx: GpuContext) -> GpuRunner {
        GpuRunner { ctx, pipelines: Vec::new(), stats: RunStats::default(), fixed_blocks: None, mapping: Mapping::Lane }
    }

    fn pipeline(&mut self, p: Precision, batch: &Batch) -> Result<usize, GpuError> {
        let g = &batch.grid;
        let geometry = if batch.profile.is_some() {
            shaders::GeometryVariant::Profile
        } else {
            shaders::GeometryVariant::Constant
        };
        let vehicle = shaders::VehicleVariant::of(batch.bogie);
        let key = (p, self.mapping, g.nx, g.ny, format!("{:?}", g.bound), geometry, vehicle);
        if let Some(i) = self.pipelines.iter().position(|q| q.key == key) {
            return Ok(i);
        }
        self.ctx.check_precision(p)?;
        let source = shaders::step_module(p, self.mapping, g, geometry, vehicle);
        let pipeline = compile(&self.ctx, source, shaders::ENTRY, &format!("step ({})", p.name()))?;
        self.pipelines.push(Pipeline { key, pipeline });
        Ok(self.pipelines.len() - 1)
    }

    /// `depth` record blocks of `wheelsets` ΣY rows each.
    fn upload(
        &self,
        hb: &HostBuffers,
        p: Precision,
        (depth, wheelsets): (usize, usize),
        pipe: &wgpu::ComputePipeline,
    ) -> Buffers {
        let d = &self.ctx.device;
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
        let init = |label: &str, contents: &[u8]| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage: storage })
        };
        let empty = |label: &str, size: usize, usage: wgpu::BufferUsages| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(4) as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        let rb = real_bytes(p);
        let read = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let params = empty(
            "params",
            std::mem::size_of::<StepParams>(),
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let model = init("model", &reals(&hb.model, p));
        let consts = init("consts", &reals(&hb.consts, p));
        let nodes = init("nodes", &reals(&hb.nodes, p));
        let lanes = init("lanes", bytemuck::cast_slice(&hb.lanes));
        let tables = init("tables", bytemuck::cast_slice(&hb.tables));
        let state = init("state", &reals(&hb.state, p));
        let status = init("status", bytemuck::cast_slice(&vec![0u32; layout::STATUS_ROWS * hb.padded]));
        let record = empty("record", rb * depth * wheelsets * hb.padded, storage);
        let record_read = empty("record read", rb * depth * wheelsets * hb.padded, read);
        let result_read = empty("result read", rb * layout::RESULT_ROWS.len() * hb.padded, read);
        let status_read = empty("status read", 4 * layout::STATUS_ROWS * hb.padded, read);
        // Binding 9, the profile table, exists only in the profile variant's module.
        let profile = hb.profile.as_ref().map(|t| init("profile", &reals(t, p)));
        let entries: Vec<wgpu::BindGroupEntry> =
            [&params, &model, &consts, &nodes, &lanes, &tables, &state, &status, &record]
                .into_iter()
                .chain(profile.as_ref())
                .enumerate()
                .map(|(k, b)| wgpu::BindGroupEntry { binding: k as u32, resource: b.as_entire_binding() })
                .collect();
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bogieopt step"),
            layout: &pipe.get_bind_group_layout(0),
            entries: &entries,
        });
        Buffers { params, state, status, record, record_read, result_read, status_read, bind }
    }

    /// Maps `buf[..size]`, copies it out, unmaps.
    fn read(&self, buf: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        read_buffer(&self.ctx, buf, size)
    }

    /// Integrates `batch` (width = the mapping's candidates per workgroup) on the device
    /// at `precision` and returns what the CPU backends return: a [`RunBuffers`] holding
    /// the objective sums, fail codes and shift-force records, for `sim::run::finish`.
    /// `progress(steps_done, steps_total)` runs between dispatches.
    pub fn run(
        &mut self,
        batch: &Batch,
        precision: Precision,
        progress: Option<&dyn Fn(u64, u64)>,
    ) -> Result<RunBuffers, GpuError> {
        // Pipeline compilation (once per precision, mapping and grid) is not upload time.
        let pi = self.pipeline(precision, batch)?;
        let t_up = Instant::now();
        assert_eq!(batch.width, self.mapping.lanes_per_group(), "batch laid out for another mapping");
        let hb = HostBuffers::from_batch(batch);
        let pipe = self.pipelines[pi].pipeline.clone();
        // The bogie records both wheelsets' ΣY per block (`Batch::rec_offset`).
        let wheelsets = shaders::VehicleVariant::of(batch.bogie).wheelsets();
        let limit = self.ctx.device.limits().max_storage_buffer_binding_size;
        let depth = record_depth(hb.padded * wheelsets, real_bytes(precision), limit);
        let bufs = self.upload(&hb, precision, (depth, wheelsets), &pipe);
        let mut stats = RunStats {
            upload: t_up.elapsed(),
            device_bytes: hb.device_bytes(real_bytes(precision), depth * wheelsets),
            ..Default::default()
        };
        let every = batch.record_every;
        let pad = hb.padded;
        let rb = real_bytes(precision);
        let groups = (pad / self.mapping.lanes_per_group()) as u32;
        let mut out = RunBuffers::new(batch);
        let inv = 1.0 / every as f64;
        // K starts small and adapts to TARGET_DISPATCH from the measured time per step.
        let mut k_blocks: usize = 4;
        let mut n: u64 = 0;
        let t_run = Instant::now();
        while n < hb.n_max {
            let remaining_blocks = (hb.n_max - n).div_ceil(every) as usize;
            let kb = self.fixed_blocks.unwrap_or(k_blocks).min(remaining_blocks).clamp(1, depth);
            let count = kb as u64 * every;
            let sp = StepParams {
                padded: pad as u32,
                n_start: u32::try_from(n).expect("steps fit u32"),
                n_count: count as u32,
                record_every: every as u32,
            };
            let t0 = Instant::now();
            self.ctx.queue.write_buffer(&bufs.params, 0, bytemuck::bytes_of(&sp));
            let mut enc = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            {
                let mut pass =
                    enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes: None });
                pass.set_pipeline(&pipe);
                pass.set_bind_group(0, &bufs.bind, &[]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
            let rec_bytes = (rb * kb * wheelsets * pad) as u64;
            enc.copy_buffer_to_buffer(&bufs.record, 0, &bufs.record_read, 0, rec_bytes);
            self.ctx.queue.submit([enc.finish()]);
            let rec = from_reals(&self.read(&bufs.record_read, rec_bytes)?, precision);
            let elapsed = t0.elapsed();
            stats.dispatches += 1;
            // Lane i's records: each wheelset's blocks in turn (`sim::run::finish`).
            for j in 0..kb {
                let k = (n / every) as usize + j;
                for i in 0..hb.len {
                    let base = batch.rec_offset[i];
                    let per = (batch.rec_offset[i + 1] - base) / wheelsets;
                    if k < per {
                        for w in 0..wheelsets {
                            out.records[base + w * per + k] = rec[(j * wheelsets + w) * pad + i] * inv;
                        }
                    }
                }
            }
            n += count;
            if let Some(p) = progress {
                p(n.min(hb.n_max), hb.n_max);
            }
            let per_block = elapsed.as_secs_f64() / kb as f64;
            let want = (TARGET_DISPATCH.as_secs_f64() / per_block.max(1e-9)) as usize;
            k_blocks = want.clamp(1, (2 * kb).min(depth));
        }
        stats.dispatch = t_run.elapsed();

        let t_fin = Instant::now();
        let rows = layout::RESULT_ROWS;
        let res_bytes = (rb * rows.len() * pad) as u64;
        let st_bytes = (4 * layout::STATUS_ROWS * pad) as u64;
        let mut enc = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(&bufs.state, (rb * rows.start * pad) as u64, &bufs.result_read, 0, res_bytes);
        enc.copy_buffer_to_buffer(&bufs.status, 0, &bufs.status_read, 0, st_bytes);
        self.ctx.queue.submit([enc.finish()]);
        let res = from_reals(&self.read(&bufs.result_read, res_bytes)?, precision);
        let status: Vec<u32> = bytemuck::pod_collect_to_vec(&self.read(&bufs.status_read, st_bytes)?);
        stats.final_readback = t_fin.elapsed();

        let row = |k: usize, i: usize| res[(k - rows.start) * pad + i];
        let w = batch.width;
        for i in 0..hb.len {
            let (c, l) = (i / w, i % w);
            // Device row k is CPU state field k (both generated from `layout::state`).
            for k in rows.start..layout::S_FAIL_VALUE {
                out.state[(c * sf::FIELDS + k) * w + l] = row(k, i);
            }
            out.fail_code[i] = status[layout::T_FAIL_CODE * pad + i];
            out.fail_step[i] = status[layout::T_FAIL_STEP * pad + i] as u64;
            out.fail_value[i] = row(layout::S_FAIL_VALUE, i);
        }
        self.stats = stats;
        Ok(out)
    }
}

/// Maps `buf[..size]` of `ctx`'s device, copies it out, unmaps.
pub(super) fn read_buffer(ctx: &GpuContext, buf: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
    let slice = buf.slice(..size);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
    let out = slice.get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?.to_vec();
    buf.unmap();
    Ok(out)
}

/// Compiles WGSL `source` on `ctx`'s device into the compute pipeline of `entry` (bind group
/// layout derived from what the entry uses); a validation error names `name`.
pub(super) fn compile(
    ctx: &GpuContext,
    source: String,
    entry: &str,
    name: &str,
) -> Result<wgpu::ComputePipeline, GpuError> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Shader { name: name.to_string(), reason: e.to_string() });
    }
    Ok(pipeline)
}
