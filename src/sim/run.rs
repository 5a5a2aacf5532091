//! The lockstep step loop over one chunk of `L::WIDTH` lanes of a [`Batch`], resumable:
//! [`run_steps`] loads the lanes' state from [`ChunkBuffers`], integrates steps
//! [n_from, n_to) and stores it back, so a batch can run K steps at a time (progress,
//! a GPU dispatch's worth) and give the same bits as one block.
//!
//! All lanes share dt, the FASTSIM grid and the step counter n; each lane has its own
//! window [n0, n1) and end n_end in steps (speeds differ, so durations differ). A lane
//! stops changing (its state is selected, not branched) once n ≥ n_end or once it failed.
//! The loop allocates nothing: outputs are plain arrays written by index (fail code, the
//! failing value and step, the shift-force record); `finish` (host) turns them into an
//! [`Outcome`].

use super::{BodyOutcome, BogieOutcome, Motion, Outcome, Status};
use crate::contact::fastsim::Solver;
use crate::dynamics::bogie::{
    BogieLanes, BogieState, FRAME_PITCH, FRAME_ROLL, FRAME_Y, FRAME_YAW, FRAME_Z, WHEELSET_SIDE,
};
use crate::dynamics::model::ModelField;
use crate::dynamics::{rk4_step, ModelLanes, Outputs, State, TrackSample, TrackSource, PSI, X, Y};
use crate::lane::Lane;
use crate::layout::{
    hermite_sample, state as sf, Batch, ChunkBuffers, FailCode, RunBuffers, BODY_CODE, TABLES_PER_TRACK,
};
use crate::objectives::accumulate::{flange_wear_sq, kahan_add};
use crate::objectives::signal::{instability_rms, safety_objective};
use crate::objectives::Accumulators;

/// One row of a `--trace`: time, state and outputs of lane 0, f64. In the bogie model
/// `state`/`out` are the leading wheelset's, `trailing`/`trailing_out` the trailing
/// one's and `frame` the frame's positions then rates (zero in the wheelset model).
#[derive(Clone, Copy, Debug)]
pub struct TraceRow {
    pub t: f64,
    pub s: f64,
    pub state: State<f64>,
    pub out: Outputs<f64>,
    pub trailing: State<f64>,
    pub trailing_out: Outputs<f64>,
    pub frame: [f64; 10],
}

/// The last step + 1 of the chunk starting at lane `base`.
pub fn chunk_end(batch: &Batch, base: usize) -> u64 {
    batch.n_end[base..base + batch.width].iter().copied().max().unwrap_or(0)
}

/// The state fields of each wheelset's positions and rates, and of its Y/Q filters, ΣY
/// block and wear sum (leading first).
const WHEELSET_Q: [usize; 2] = [sf::Q, sf::Q_TRAIL];
const WHEELSET_V: [usize; 2] = [sf::V, sf::V_TRAIL];
const WHEELSET_D: [usize; 2] = [sf::DAMPER, sf::DAMPER_TRAIL];
const WHEELSET_YQ_F: [usize; 2] = [sf::YQ_F, sf::YQ_F_TRAIL];
const WHEELSET_SY: [usize; 2] = [sf::SY_BLOCK, sf::SY_BLOCK_TRAIL];

/// Integrates steps [n_from, n_to) of lanes [base, base + L::WIDTH) of `batch`, resuming
/// from and storing back into `buf`. Returns whether any lane is still active at `n_to`
/// (false: the chunk is done). `trace` (lane `base` only) is called every `record_every`
/// steps. `solver` runs FASTSIM (see [`Solver`]).
///
/// Either vehicle model (`batch.bogie`, a uniform branch): the wheelset model integrates
/// the first wheelset of the [`BogieState`] alone, with the operations of its own
/// right-hand side; the bogie integrates both wheelsets and the frame, the trailing
/// wheelset on the track a wheelbase behind the leading one.
///
/// Generic and always inlined: its instantiations, one per lane type and instruction set,
/// are the kernels of `crate::batch::isa`; call those.
#[inline(always)]
pub fn run_steps<L: Lane>(
    batch: &Batch,
    base: usize,
    buf: &mut ChunkBuffers,
    n_from: u64,
    n_to: u64,
    mut trace: Option<&mut dyn FnMut(&TraceRow)>,
    solver: impl Solver,
) -> bool {
    let w = L::WIDTH;
    assert!(base + w <= batch.padded && batch.width == w, "chunk beyond the batch or of another width");
    let (dt, record_every, grid, pad) = (batch.dt, batch.record_every, &batch.grid, batch.padded);
    let bogie = batch.bogie;
    let shape = crate::dynamics::bogie::Shape { bogie, maxwell: batch.maxwell };
    let wheelsets = if bogie { 2 } else { 1 };
    let lookup = || batch.profile.as_deref().map(|t| t.lookup::<L>());
    let mut lookups = [lookup(), if bogie { lookup() } else { None }];
    let m = ModelLanes::<L>::load(&batch.model, pad, base);
    let bl = BogieLanes::from_model(&m);
    let ld = |k: usize| L::from_fn(|l| buf.state[k * w + l]);
    let mut st = BogieState::<L>::zero();
    for j in 0..wheelsets {
        for c in 0..5 {
            st.wheelsets[j].q[c] = ld(WHEELSET_Q[j] + c);
            st.wheelsets[j].v[c] = ld(WHEELSET_V[j] + c);
            st.wheelsets[j].d[c] = ld(WHEELSET_D[j] + c);
        }
    }
    if bogie {
        for c in 0..5 {
            st.frame_q[c] = ld(sf::FRAME_Q + c);
            st.frame_v[c] = ld(sf::FRAME_V + c);
        }
    }
    let mut acc = Accumulators::<L>::new();
    acc.wear_sq = ld(sf::WEAR_SQ);
    acc.wear_c = ld(sf::WEAR_C);
    acc.accel_sq = ld(sf::ACCEL_SQ);
    acc.accel_c = ld(sf::ACCEL_C);
    acc.max_abs_y = ld(sf::MAX_ABS_Y);
    acc.flange_steps = ld(sf::FLANGE_STEPS);
    acc.peak_flange = ld(sf::PEAK_FLANGE);
    acc.flange_wear_sq = ld(sf::FLANGE_WEAR_SQ);
    acc.flange_wear_c = ld(sf::FLANGE_WEAR_C);
    let mut max_yq = ld(sf::MAX_YQ);
    let zero = L::zero();
    let mut yq_f = [[zero; 2]; 2];
    let mut sy_block = [zero; 2];
    for j in 0..wheelsets {
        yq_f[j] = [ld(WHEELSET_YQ_F[j]), ld(WHEELSET_YQ_F[j] + 1)];
        sy_block[j] = ld(WHEELSET_SY[j]);
    }
    // The bogie's own sums: the trailing wheelset's wear, and each body's y and ψ.
    let mut wear_trail = [zero; 2];
    let mut flange_wear_trail = [zero; 2];
    let mut bodies = [[zero; 6]; 3];
    if bogie {
        wear_trail = [ld(sf::WEAR_SQ_TRAIL), ld(sf::WEAR_C_TRAIL)];
        flange_wear_trail = [ld(sf::FLANGE_WEAR_SQ_TRAIL), ld(sf::FLANGE_WEAR_C_TRAIL)];
        for (b, body) in bodies.iter_mut().enumerate() {
            for (k, v) in body.iter_mut().enumerate() {
                *v = ld(sf::BODY + 6 * b + k);
            }
        }
    }
    let mut failed = L::from_fn(|l| (buf.fail_code[l] != 0) as u8 as f64).gt(L::zero());

    let n0 = L::from_fn(|l| batch.n0[base + l] as f64);
    let n1 = L::from_fn(|l| batch.n1[base + l] as f64);
    let n_end = L::from_fn(|l| batch.n_end[base + l] as f64);
    let n_stop = n_to.min(chunk_end(batch, base));
    // Track positions s = V t + x in f64 from the f64 speeds (an f32 lane's rounded speed
    // would misplace the track over a run).
    let mut speed = [[0.0f64; 3]; 16];
    let mut tables = [0usize; 16];
    // How far behind the leading wheelset each wheelset runs, per lane (m, f64: the
    // trailing one a wheelbase 2a, which may differ between lanes).
    let mut behind = [[0.0f64; 2]; 16];
    for l in 0..w {
        let f = |k| batch.model_field(k, base + l);
        speed[l] = [f(ModelField::speed), f(ModelField::speed_ramp), f(ModelField::ramp_start)];
        tables[l] = TABLES_PER_TRACK * batch.track[base + l] as usize;
        if bogie {
            behind[l][1] = 2.0 * f(ModelField::semi_wheelbase);
        }
    }
    // A chunk with a speed ramp re-derives its speed-dependent constants every step (a
    // uniform branch; lanes without a ramp keep theirs bit for bit).
    let ramped = speed[..w].iter().any(|v| v[1] != 0.0);
    let yq_rate = L::splat(dt / YQ_FILTER_LENGTH);

    for n in n_from..n_stop {
        let nf = L::splat(n as f64);
        let active = L::and(nf.lt(n_end), L::not(failed));
        if !L::any(active) {
            break;
        }
        let t = n as f64 * dt;
        let mut track = ChunkTrack { batch, tables: &tables, speed: &speed, behind: &behind, t };
        let ms = if ramped { m.at_time(t) } else { m };
        let (next, outs, k1) = rk4_step(&ms, &bl, shape, grid, &mut lookups, &st, dt, &mut track, solver);
        let in_window = L::and(active, L::and(nf.ge(n0), nf.lt(n1)));
        let lead = &st.wheelsets[0];
        if bogie {
            let half = L::splat(0.5);
            let wear = |o: &Outputs<L>| half * (o.wear[0] * o.wear[0] + o.wear[1] * o.wear[1]);
            acc.add_terms(in_window, wear(&outs[0]), frame_box_accel_sq(&ms, &bl, &k1), &outs, lead.q[Y]);
            let [ws, wc] = &mut wear_trail;
            kahan_add(ws, wc, L::select(in_window, wear(&outs[1]), zero));
            let [fs, fc] = &mut flange_wear_trail;
            kahan_add(fs, fc, L::select(in_window, flange_wear_sq(&outs[1]), zero));
            let trail = &st.wheelsets[1];
            let pose =
                [(lead.q[Y], lead.q[PSI]), (trail.q[Y], trail.q[PSI]), (st.frame_q[FRAME_Y], st.frame_q[FRAME_YAW])];
            for (body, (y, yaw)) in bodies.iter_mut().zip(pose) {
                let [ys, yc, ps, pc, my, mp] = body;
                kahan_add(ys, yc, L::select(in_window, y, zero));
                kahan_add(ps, pc, L::select(in_window, yaw, zero));
                *my = L::select(in_window, my.max(y.abs()), *my);
                *mp = L::select(in_window, mp.max(yaw.abs()), *mp);
            }
        } else {
            acc.add(in_window, &outs[0], lead.q[Y]);
        }
        // Y/Q through a first-order low-pass of time constant YQ_FILTER_LENGTH / V.
        let alpha = (yq_rate * ms.speed).min(L::splat(1.0));
        let mut derailed = L::mask_splat(false);
        let mut nadal = L::mask_splat(false);
        for j in 0..wheelsets {
            let out = &outs[j];
            sy_block[j] += L::select(active, out.sum_y, zero);
            let f = &mut yq_f[j];
            for i in 0..2 {
                f[i] = L::select(active, f[i] + alpha * (out.yq[i] - f[i]), f[i]);
            }
            max_yq = L::select(in_window, max_yq.max(f[0].max(f[1])), max_yq);
            // Failure: the flange overlap beyond the derailment limit, or (in the window)
            // Y/Q beyond Nadal's limit, on any wheel; or a non-finite state (below).
            derailed = L::or(
                derailed,
                L::or(out.flange_overlap[0].gt(m.derail_overlap), out.flange_overlap[1].gt(m.derail_overlap)),
            );
            nadal = L::or(nadal, L::and(in_window, L::or(f[0].gt(m.nadal_limit), f[1].gt(m.nadal_limit))));
        }
        let bad = L::and(active, L::or(L::not(next.finite(shape)), L::or(derailed, nadal)));
        if L::any(bad) {
            for l in 0..w {
                if L::mask_extract(bad, l) {
                    let limits = (m.derail_overlap.extract(l), m.nadal_limit.extract(l));
                    let (code, value) = failure_code(&outs[..wheelsets], &next, bogie, l, limits, &yq_f, in_window);
                    buf.fail_code[l] = code;
                    buf.fail_value[l] = value;
                    buf.fail_step[l] = n;
                }
            }
            failed = L::or(failed, bad);
        }
        // The trace row pairs the state at t with the outputs at t (RK4's first stage).
        if let Some(f) = trace.as_mut() {
            if n % record_every == 0 {
                let mut frame = [0.0; 10];
                for c in 0..5 {
                    frame[c] = st.frame_q[c].extract(0);
                    frame[5 + c] = st.frame_v[c].extract(0);
                }
                f(&TraceRow {
                    t,
                    s: track_distance(&speed[0], t) + lead.q[X].extract(0),
                    state: extract_state(lead, 0),
                    out: extract_outputs(&outs[0], 0),
                    trailing: extract_state(&st.wheelsets[1], 0),
                    trailing_out: extract_outputs(&outs[1], 0),
                    frame,
                });
            }
        }
        let advance = L::and(active, L::not(bad));
        st = BogieState::select(advance, &next, &st, shape);

        if (n + 1) % record_every == 0 {
            let inv = 1.0 / record_every as f64;
            let k = ((n + 1) / record_every - 1) as usize;
            for l in 0..w {
                let i = base + l;
                if n < batch.n_end[i] && buf.fail_code[l] == 0 {
                    let per = (batch.rec_offset[i + 1] - batch.rec_offset[i]) / wheelsets;
                    for (j, block) in sy_block.iter().enumerate().take(wheelsets) {
                        buf.records[batch.rec_offset[i] - buf.rec_base + j * per + k] = block.extract(l) * inv;
                    }
                }
            }
            sy_block = [zero; 2];
        }
    }
    let mut store = |k: usize, v: L| {
        for l in 0..w {
            buf.state[k * w + l] = v.extract(l);
        }
    };
    for j in 0..wheelsets {
        for c in 0..5 {
            store(WHEELSET_Q[j] + c, st.wheelsets[j].q[c]);
            store(WHEELSET_V[j] + c, st.wheelsets[j].v[c]);
            store(WHEELSET_D[j] + c, st.wheelsets[j].d[c]);
        }
        store(WHEELSET_YQ_F[j], yq_f[j][0]);
        store(WHEELSET_YQ_F[j] + 1, yq_f[j][1]);
        store(WHEELSET_SY[j], sy_block[j]);
    }
    store(sf::WEAR_SQ, acc.wear_sq);
    store(sf::WEAR_C, acc.wear_c);
    store(sf::ACCEL_SQ, acc.accel_sq);
    store(sf::ACCEL_C, acc.accel_c);
    store(sf::MAX_ABS_Y, acc.max_abs_y);
    store(sf::FLANGE_STEPS, acc.flange_steps);
    store(sf::PEAK_FLANGE, acc.peak_flange);
    store(sf::FLANGE_WEAR_SQ, acc.flange_wear_sq);
    store(sf::FLANGE_WEAR_C, acc.flange_wear_c);
    store(sf::MAX_YQ, max_yq);
    if bogie {
        for c in 0..5 {
            store(sf::FRAME_Q + c, st.frame_q[c]);
            store(sf::FRAME_V + c, st.frame_v[c]);
        }
        store(sf::WEAR_SQ_TRAIL, wear_trail[0]);
        store(sf::WEAR_C_TRAIL, wear_trail[1]);
        store(sf::FLANGE_WEAR_SQ_TRAIL, flange_wear_trail[0]);
        store(sf::FLANGE_WEAR_C_TRAIL, flange_wear_trail[1]);
        for (b, body) in bodies.iter().enumerate() {
            for (k, v) in body.iter().enumerate() {
                store(sf::BODY + 6 * b + k, *v);
            }
        }
    }
    // Still work to do: some unfailed lane has not reached its end.
    (0..w).any(|l| buf.fail_code[l] == 0 && n_stop < batch.n_end[base + l])
}

/// The bogie's Γc integrand: the mean over the four axle boxes of the frame's squared
/// lateral and vertical acceleration there (track frame), from the frame's
/// accelerations `d.frame_v`. Box (j, σ) at (a_j, σ b, 0): lateral ÿ_f + a_j ψ̈_f,
/// vertical z̈_f + σ b φ̈_f − a_j χ̈_f; the σ terms cancel in the mean's cross products:
/// ¼ Σ = ½ Σ_j (a_yj² + a_zj²) + b² φ̈_f².
#[inline(always)]
fn frame_box_accel_sq<L: Lane>(m: &ModelLanes<L>, b: &BogieLanes<L>, d: &BogieState<L>) -> L {
    let f = &d.frame_v;
    let mut s = L::zero();
    for side in WHEELSET_SIDE {
        let aj = L::splat(side) * b.a;
        let ay = f[FRAME_Y] + aj * f[FRAME_YAW];
        let az = f[FRAME_Z] - aj * f[FRAME_PITCH];
        s += ay * ay + az * az;
    }
    L::splat(0.5) * s + m.arm2 * f[FRAME_ROLL] * f[FRAME_ROLL]
}

/// The track length over which Y/Q is low-passed, m: a first-order filter of time
/// constant 1 m / V has the mean delay of EN 14363's 2 m sliding mean (a sliding mean
/// needs a history the step loop does not keep).
pub const YQ_FILTER_LENGTH: f64 = 1.0;

/// Distance run by time t (m) at speed (V0, ramp a, ramp start t_r):
/// `V0 t + a max(0, t − t_r)² / 2` (exactly V0 t without a ramp).
#[inline(always)]
pub fn track_distance(speed: &[f64; 3], t: f64) -> f64 {
    let tau = (t - speed[2]).max(0.0);
    speed[0] * t + 0.5 * speed[1] * tau * tau
}

/// The chunk's tracks at step time t.
struct ChunkTrack<'a> {
    batch: &'a Batch,
    tables: &'a [usize; 16],
    /// (V0, dV/dt, ramp start) per lane.
    speed: &'a [[f64; 3]; 16],
    /// Distance of each wheelset behind the leading one, per lane, m.
    behind: &'a [[f64; 2]; 16],
    t: f64,
}

impl<L: Lane> TrackSource<L> for ChunkTrack<'_> {
    #[inline(always)]
    fn sample(&mut self, offset: f64, x: L, wheelset: usize) -> TrackSample<L> {
        sample_track(self.batch, self.tables, self.speed, self.behind, wheelset, self.t + offset, x)
    }
}

/// Track under wheelset `wheelset` of each lane at time t (s = V t + x − its distance
/// behind the leading one), gathered lane by lane from the flat tables.
#[inline(always)]
fn sample_track<L: Lane>(
    batch: &Batch,
    tables: &[usize; 16],
    speed: &[[f64; 3]; 16],
    behind: &[[f64; 2]; 16],
    wheelset: usize,
    t: f64,
    x: L,
) -> TrackSample<L> {
    let mut buf = [[0.0f64; 6]; 16];
    let (nodes, desc) = (&batch.tables.nodes[..], &batch.tables.tables[..]);
    for (l, b) in buf.iter_mut().enumerate().take(L::WIDTH) {
        let r = tables[l];
        let s = track_distance(&speed[l], t) + x.extract(l) - behind[l][wheelset];
        let (zl, dzl) = hermite_sample(nodes, &desc[r], s);
        let (zr, dzr) = hermite_sample(nodes, &desc[r + 1], s);
        let (y, dy) = hermite_sample(nodes, &desc[r + 2], s);
        *b = [zl, dzl, zr, dzr, y, dy];
    }
    TrackSample {
        z: [L::from_fn(|l| buf[l][0]), L::from_fn(|l| buf[l][2])],
        dz: [L::from_fn(|l| buf[l][1]), L::from_fn(|l| buf[l][3])],
        y: L::from_fn(|l| buf[l][4]),
        dy: L::from_fn(|l| buf[l][5]),
    }
}

/// The fail code of lane l (a [`FailCode`] plus [`BODY_CODE`] × the body: 0 the
/// (leading) wheelset, 1 the trailing wheelset, 2 the frame) and the value that failed:
/// derailment (left first, leading wheelset first), then Nadal (where the lane is judged:
/// in its window), then a non-finite state.
fn failure_code<L: Lane>(
    outs: &[Outputs<L>],
    next: &BogieState<L>,
    bogie: bool,
    l: usize,
    (limit, nadal_limit): (f64, f64),
    yq: &[[L; 2]; 2],
    in_window: L::Mask,
) -> (u32, f64) {
    let code = |c: FailCode, body: usize| c as u32 + BODY_CODE * body as u32;
    for (j, out) in outs.iter().enumerate() {
        let ov = [out.flange_overlap[0].extract(l), out.flange_overlap[1].extract(l)];
        if ov[0] > limit {
            return (code(FailCode::DerailedLeft, j), ov[0]);
        }
        if ov[1] > limit {
            return (code(FailCode::DerailedRight, j), ov[1]);
        }
    }
    if L::mask_extract(in_window, l) {
        for (j, f) in yq.iter().enumerate().take(outs.len()) {
            let f = [f[0].extract(l), f[1].extract(l)];
            if f[0] > nadal_limit {
                return (code(FailCode::NadalLeft, j), f[0]);
            }
            if f[1] > nadal_limit {
                return (code(FailCode::NadalRight, j), f[1]);
            }
        }
    }
    let bodies: [(&[L; 5], &[L; 5]); 3] = [
        (&next.wheelsets[0].q, &next.wheelsets[0].v),
        (&next.wheelsets[1].q, &next.wheelsets[1].v),
        (&next.frame_q, &next.frame_v),
    ];
    for (b, (q, v)) in bodies.iter().enumerate().take(if bogie { 3 } else { 1 }) {
        for i in 0..5 {
            let (q, v) = (q[i].extract(l), v[i].extract(l));
            if !q.is_finite() || !v.is_finite() {
                return (code(FailCode::from_u32(i as u32 + 1), b), if q.is_finite() { v } else { q });
            }
        }
    }
    (FailCode::NonFiniteX as u32, f64::NAN)
}

fn extract_state<L: Lane>(s: &State<L>, l: usize) -> State<f64> {
    let mut r = State::<f64>::zero();
    for i in 0..5 {
        r.q[i] = s.q[i].extract(l);
        r.v[i] = s.v[i].extract(l);
        r.d[i] = s.d[i].extract(l);
    }
    r
}

fn extract_outputs<L: Lane>(o: &Outputs<L>, l: usize) -> Outputs<f64> {
    use crate::contact::fastsim::CreepForces;
    let e2 = |a: [L; 2]| [a[0].extract(l), a[1].extract(l)];
    let cf = |c: &CreepForces<L>| CreepForces { fx: c.fx.extract(l), fy: c.fy.extract(l), mz: c.mz.extract(l) };
    Outputs {
        xi: e2(o.xi),
        eta: e2(o.eta),
        spin: e2(o.spin),
        normal: e2(o.normal),
        creep: [cf(&o.creep[0]), cf(&o.creep[1])],
        wear: e2(o.wear),
        flange_wear: e2(o.flange_wear),
        flange_overlap: e2(o.flange_overlap),
        flange_force: e2(o.flange_force),
        sum_y: o.sum_y.extract(l),
        accel: [o.accel[0].extract(l), o.accel[1].extract(l), o.accel[2].extract(l)],
        yq: e2(o.yq),
    }
}

/// Host-side finish of (sorted) lane `i` of `batch`: the objective vector from the
/// stored sums, the failure code and the shift-force record(s).
///
/// In the bogie model (docs/model.md §10): Γw is the sum of the two wheelsets' Γw (each
/// the wheelset model's: the rms over its two wheels), Γc the frame's at the four axle
/// boxes, Γs and the instability rms the larger of the two wheelsets', max |y| the larger
/// wheelset's; [`Outcome::bogie`] carries each body's part.
pub fn finish(bufs: &RunBuffers, batch: &Batch, i: usize) -> Outcome {
    let (dt, every) = (batch.dt, batch.record_every);
    let nwin = (batch.n1[i] - batch.n0[i]) as f64;
    let stored = bufs.fail_code[i];
    let (code, _) = FailCode::split(stored);
    let ok = code == FailCode::Ok;
    let nan = f64::NAN;
    let speed = batch.model_field(ModelField::speed, i);
    let wheelsets = if batch.bogie { 2 } else { 1 };
    // (Γs, instability rms) of each wheelset's record.
    let mut shift = [(nan, nan); 2];
    if ok {
        // Sample k of the record is the mean over steps [kD, kD + D): its time stamp is
        // the block centre (kD + (D − 1)/2) dt. The pipeline assumes samples from t = 0, so
        // shift the window by that offset instead.
        let offset = 0.5 * (every as f64 - 1.0) * dt;
        let t0 = batch.n0[i] as f64 * dt - offset;
        let t1 = batch.n1[i] as f64 * dt - offset;
        let all = &bufs.records[batch.rec_offset[i]..batch.rec_offset[i + 1]];
        let de = dt * every as f64;
        for (j, rec) in all.chunks_exact(all.len() / wheelsets).enumerate() {
            shift[j] = (
                safety_objective(rec, de, speed, t0, t1, &batch.safety),
                instability_rms(rec, de, speed, t0, t1, &batch.safety),
            );
        }
    }
    let nadal = batch.model_field(ModelField::nadal_limit, i);
    let status = if ok {
        Status::Ok
    } else {
        let limit = batch.model_field(ModelField::derail_overlap, i);
        let reason = FailCode::stored_message(stored, batch.bogie, bufs.fail_value[i], limit, nadal);
        Status::Failed { reason, time: bufs.fail_step[i] as f64 * dt }
    };
    let rms = |k: usize| if ok { (bufs.get(k, i) / nwin).sqrt() } else { nan };
    let mut o = Outcome {
        wear: rms(sf::WEAR_SQ),
        wear_flange: rms(sf::FLANGE_WEAR_SQ),
        comfort: rms(sf::ACCEL_SQ),
        safety: shift[0].0,
        safety_limit: batch.safety_limit[i],
        status,
        max_lateral_displacement: bufs.get(sf::MAX_ABS_Y, i),
        flange_contact_fraction: bufs.get(sf::FLANGE_STEPS, i) / nwin,
        peak_flange_force: bufs.get(sf::PEAK_FLANGE, i),
        instability_rms: shift[0].1,
        max_y_over_q: bufs.get(sf::MAX_YQ, i),
        nadal_limit: (nadal < crate::sim::setup::NO_NADAL_LIMIT).then_some(nadal),
        steps: if ok { batch.n_end[i] } else { bufs.fail_step[i] },
        bogie: None,
    };
    if batch.bogie {
        let wear = [o.wear, rms(sf::WEAR_SQ_TRAIL)];
        let flange = [o.wear_flange, rms(sf::FLANGE_WEAR_SQ_TRAIL)];
        let total = wear[0] + wear[1];
        let body = |b: usize| {
            let f = |k: usize| bufs.get(sf::BODY + 6 * b + k, i);
            let mean = |k: usize| if ok { f(k) / nwin } else { nan };
            BodyOutcome {
                y: Motion { mean: mean(sf::BODY_Y_SUM), max: f(sf::BODY_MAX_Y) },
                yaw: Motion { mean: mean(sf::BODY_YAW_SUM), max: f(sf::BODY_MAX_YAW) },
                wear: wear.get(b).copied(),
                wear_share: wear.get(b).map(|w| w / total),
                wear_flange: flange.get(b).copied(),
                safety: shift.get(b).map(|s| s.0),
                instability_rms: shift.get(b).map(|s| s.1),
            }
        };
        let (lead, trail) = (body(0), body(1));
        o.wear = total;
        o.wear_flange = flange[0] + flange[1];
        o.safety = shift[0].0.max(shift[1].0);
        o.instability_rms = shift[0].1.max(shift[1].1);
        o.max_lateral_displacement = lead.y.max.max(trail.y.max);
        o.bogie = Some(Box::new(BogieOutcome { wheelsets: [lead, trail], frame: body(2) }));
    }
    o
}
