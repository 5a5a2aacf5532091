// Mirror of the step loop of src/sim/run.rs (`run_chunk`) for one lane per invocation,
// resumable: a dispatch integrates steps [n_start, n_start + n_count) of every lane, with the
// lane state, accumulators and ΣY block sum kept in `state` between dispatches.
//
// Buffer layout (rows of `padded` lanes, row constants generated in the prelude):
//   model[MF_* * padded + i]  ModelScalars fields, real
//   consts                    [dt, dt/6, then (s0, h) per track table], real
//   nodes                     Hermite tables, (value, slope) per node, real
//   lanes[L_* * padded + i]   n0, n1, n_end (steps) and the realisation index, u32
//   tables                    (offset, len) per track table, u32
//   state[S_* * padded + i]   q, v, accumulators, fail value, Kahan terms, ΣY block; the
//                             bogie's trailing wheelset, frame and per-body sums, real
//   status[T_* * padded + i]  fail code (`layout::FailCode`: 0 ok, 1..=5 non-finite
//                             x/y/z/ψ/φ, 6/7 derailed left/right, 8/9 Nadal left/right,
//                             plus BODY_CODE × the body: 0 the leading wheelset, 1 the
//                             trailing one, 2 the frame) and fail step, u32
//   record[(WHEELSETS j + w) * padded + i]
//                             ΣY block sums (not yet divided by record_every) of wheelset
//                             w in the dispatch's record blocks j = 0 .. n_count / record_every

// The uniform block and the read-only bindings 0–3 and 5 are in bindings.wgsl.
@group(0) @binding(4) var<storage, read> lanes: array<u32>;
@group(0) @binding(6) var<storage, read_write> state: array<real>;
@group(0) @binding(7) var<storage, read_write> status: array<u32>;
@group(0) @binding(8) var<storage, read_write> record: array<real>;

// The state row of wheelset j's field group whose leading (or only) wheelset's row is
// `lead` and trailing one's `trail` (`WHEELSET_Q` … of src/sim/run.rs).
fn wheelset_row(j: u32, lead: u32, trail: u32) -> u32 {
    return select(trail, lead, j == 0u);
}

// `frame_box_accel_sq` of src/sim/run.rs: the bogie's Γc integrand, the mean over the four
// axle boxes of the frame's squared lateral and vertical acceleration there.
fn frame_box_accel_sq(m: ModelLanes, b: BogieLanes, frame_accel: array<real, 5>) -> real {
    var f = frame_accel;
    var s = real(0.0);
    for (var j = 0u; j < 2u; j++) {
        let aj = wheelset_side(j) * b.a;
        let ay = f[0] + aj * f[4];
        let az = f[1] - aj * f[3];
        s += ay * ay + az * az;
    }
    return real(0.5) * s + m.raw.arm2 * f[2] * f[2];
}

// The first non-finite coordinate of the bodies the model has (`failure_code`'s last
// part): FAIL_NONFINITE_X + the coordinate + BODY_CODE × the body, FAIL_NONFINITE_X where
// only a damper state is, FAIL_OK where all are finite.
fn vehicle_non_finite(st: Vehicle) -> u32 {
    var s = st;
    for (var j = 0u; j < WHEELSETS; j++) {
        for (var i = 0u; i < 5u; i++) {
            if !is_finite(s.w[j].q[i]) || !is_finite(s.w[j].v[i]) {
                return FAIL_NONFINITE_X + i + BODY_CODE * j;
            }
        }
    }
    if VEHICLE_BOGIE {
        for (var i = 0u; i < 5u; i++) {
            if !is_finite(s.frame_q[i]) || !is_finite(s.frame_v[i]) {
                return FAIL_NONFINITE_X + i + BODY_CODE * 2u;
            }
        }
    }
    // A damper state alone non-finite: the CPU's code for it is the first coordinate's.
    for (var j = 0u; j < WHEELSETS; j++) {
        for (var i = 0u; i < 5u; i++) {
            if !is_finite(s.w[j].d[i]) {
                return FAIL_NONFINITE_X;
            }
        }
    }
    return FAIL_OK;
}

// Every invocation of a workgroup reaches the same barriers (kernels/creep_strips.wgsl):
// no early return, the step always runs and only its results are masked, as the CPU
// lanes are. `padded` is a multiple of the lanes per workgroup, so every lane is real.
@compute @workgroup_size(WORKGROUP_SIZE)
fn run_steps(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = lane_index(wid, lid);
    let pad = params.padded;
    let writer = is_writer(lid);
    let m = from_raw(model_raw(i, pad));
    let b = bogie_lanes(m);
    let dt = consts[C_DT];
    let sixth = consts[C_SIXTH];
    let n0 = lanes[L_N0 * pad + i];
    let n1 = lanes[L_N1 * pad + i];
    let n_end = lanes[L_N_END * pad + i];
    let realisation = lanes[L_TRACK * pad + i];
    let speed = m.raw.speed;
    let every = params.record_every;
    let zero = real(0.0);

    var st: Vehicle;
    var yq_f: array<array<real, 2>, WHEELSETS>;
    var sy_block: array<real, WHEELSETS>;
    for (var j = 0u; j < WHEELSETS; j++) {
        for (var c = 0u; c < 5u; c++) {
            st.w[j].q[c] = state[(wheelset_row(j, S_Q, S_Q_TRAIL) + c) * pad + i];
            st.w[j].v[c] = state[(wheelset_row(j, S_V, S_V_TRAIL) + c) * pad + i];
            st.w[j].d[c] = state[(wheelset_row(j, S_DAMPER, S_DAMPER_TRAIL) + c) * pad + i];
        }
        yq_f[j][0] = state[wheelset_row(j, S_YQ_F, S_YQ_F_TRAIL) * pad + i];
        yq_f[j][1] = state[(wheelset_row(j, S_YQ_F, S_YQ_F_TRAIL) + 1u) * pad + i];
        sy_block[j] = state[wheelset_row(j, S_SY_BLOCK, S_SY_BLOCK_TRAIL) * pad + i];
    }
    var acc = Accumulators(
        state[S_WEAR_SQ * pad + i],
        state[S_ACCEL_SQ * pad + i],
        state[S_WEAR_C * pad + i],
        state[S_ACCEL_C * pad + i],
        state[S_MAX_ABS_Y * pad + i],
        state[S_FLANGE_STEPS * pad + i],
        state[S_PEAK_FLANGE * pad + i],
        state[S_FLANGE_WEAR_SQ * pad + i],
        state[S_FLANGE_WEAR_C * pad + i],
    );
    // The bogie's own sums: the trailing wheelset's wear and flange wear (Kahan), and per
    // body (leading, trailing wheelset, frame) [Σy, c, Σψ, c, max |y|, max |ψ|].
    var wear_trail = Kahan(zero, zero);
    var flange_wear_trail = Kahan(zero, zero);
    var bodies: array<real, 18>;
    if VEHICLE_BOGIE {
        for (var c = 0u; c < 5u; c++) {
            st.frame_q[c] = state[(S_FRAME_Q + c) * pad + i];
            st.frame_v[c] = state[(S_FRAME_V + c) * pad + i];
        }
        wear_trail = Kahan(state[S_WEAR_SQ_TRAIL * pad + i], state[S_WEAR_C_TRAIL * pad + i]);
        flange_wear_trail = Kahan(state[S_FLANGE_WEAR_SQ_TRAIL * pad + i], state[S_FLANGE_WEAR_C_TRAIL * pad + i]);
        for (var k = 0u; k < 18u; k++) {
            bodies[k] = state[(S_BODY + k) * pad + i];
        }
    }
    var max_yq = state[S_MAX_YQ * pad + i];
    var fail_value = state[S_FAIL_VALUE * pad + i];
    var fail_code = status[T_FAIL_CODE * pad + i];
    var fail_step = status[T_FAIL_STEP * pad + i];

    for (var jn = 0u; jn < params.n_count; jn++) {
        let n = params.n_start + jn;
        let running = (n < n_end) & (fail_code == FAIL_OK);
        let t = real(n) * dt;
        let ms = model_at_time(m, t);
        let stepped = rk4_step(ms, b, st, dt, sixth, realisation, speed, t, lid);
        if running {
            let in_window = (n >= n0) & (n < n1);
            var outs = stepped.out;
            let lead = st.w[0];
            if VEHICLE_BOGIE {
                let touching = flange_touching(outs[0]) | flange_touching(outs[TRAILING]);
                let f = lmax(flange_force_max(outs[0]), flange_force_max(outs[TRAILING]));
                let a2 = frame_box_accel_sq(ms, b, stepped.k1_frame_v);
                acc = accumulators_add_terms(acc, in_window, wear_sq(outs[0]), a2, touching, f, flange_wear_sq(outs[0]), lead.q[1]);
                wear_trail = kahan_add(wear_trail.s, wear_trail.c, select(zero, wear_sq(outs[TRAILING]), in_window));
                flange_wear_trail = kahan_add(flange_wear_trail.s, flange_wear_trail.c, select(zero, flange_wear_sq(outs[TRAILING]), in_window));
                let trail = st.w[TRAILING];
                var pose = array<real, 6>(lead.q[1], lead.q[3], trail.q[1], trail.q[3], st.frame_q[0], st.frame_q[4]);
                for (var k = 0u; k < 3u; k++) {
                    let y = pose[2u * k];
                    let yaw = pose[2u * k + 1u];
                    let ky = kahan_add(bodies[6u * k], bodies[6u * k + 1u], select(zero, y, in_window));
                    bodies[6u * k] = ky.s;
                    bodies[6u * k + 1u] = ky.c;
                    let kp = kahan_add(bodies[6u * k + 2u], bodies[6u * k + 3u], select(zero, yaw, in_window));
                    bodies[6u * k + 2u] = kp.s;
                    bodies[6u * k + 3u] = kp.c;
                    bodies[6u * k + 4u] = select(bodies[6u * k + 4u], lmax(bodies[6u * k + 4u], abs(y)), in_window);
                    bodies[6u * k + 5u] = select(bodies[6u * k + 5u], lmax(bodies[6u * k + 5u], abs(yaw)), in_window);
                }
            } else {
                acc = accumulators_add(acc, in_window, outs[0], lead.q[1]);
            }
            // Y/Q through a first-order low-pass of time constant YQ_FILTER_LENGTH / V.
            let alpha = lmin(dt / YQ_FILTER_LENGTH * ms.raw.speed, real(1.0));
            let limit = m.raw.derail_overlap;
            // Failure (`failure_code` of src/sim/run.rs): the flange overlap beyond the
            // derailment limit on any wheel (left first, leading wheelset first), then Y/Q
            // beyond Nadal's limit in the window, then a non-finite state. A failed lane
            // keeps its last finite state.
            var code = FAIL_OK;
            var value = zero;
            for (var j = 0u; j < WHEELSETS; j++) {
                sy_block[j] += outs[j].sum_y;
                for (var w = 0u; w < 2u; w++) {
                    yq_f[j][w] = yq_f[j][w] + alpha * (outs[j].yq[w] - yq_f[j][w]);
                }
                if in_window {
                    max_yq = lmax(max_yq, lmax(yq_f[j][0], yq_f[j][1]));
                }
                for (var w = 0u; w < 2u; w++) {
                    let ov = outs[j].flange_overlap[w];
                    if (code == FAIL_OK) & (ov > limit) {
                        code = select(FAIL_DERAILED_RIGHT, FAIL_DERAILED_LEFT, w == 0u) + BODY_CODE * j;
                        value = ov;
                    }
                }
            }
            if in_window {
                for (var j = 0u; j < WHEELSETS; j++) {
                    for (var w = 0u; w < 2u; w++) {
                        if (code == FAIL_OK) & (yq_f[j][w] > m.raw.nadal_limit) {
                            code = select(FAIL_NADAL_RIGHT, FAIL_NADAL_LEFT, w == 0u) + BODY_CODE * j;
                            value = yq_f[j][w];
                        }
                    }
                }
            }
            if code == FAIL_OK {
                code = vehicle_non_finite(stepped.next);
            }
            if code != FAIL_OK {
                fail_code = code;
                fail_value = value;
                fail_step = n;
            } else {
                st = stepped.next;
            }
        }
        if (n + 1u) % every == 0u {
            for (var j = 0u; j < WHEELSETS; j++) {
                if writer {
                    record[(((jn + 1u) / every - 1u) * WHEELSETS + j) * pad + i] = sy_block[j];
                }
                sy_block[j] = zero;
            }
        }
    }

    if !writer {
        return;
    }
    for (var j = 0u; j < WHEELSETS; j++) {
        for (var c = 0u; c < 5u; c++) {
            state[(wheelset_row(j, S_Q, S_Q_TRAIL) + c) * pad + i] = st.w[j].q[c];
            state[(wheelset_row(j, S_V, S_V_TRAIL) + c) * pad + i] = st.w[j].v[c];
            state[(wheelset_row(j, S_DAMPER, S_DAMPER_TRAIL) + c) * pad + i] = st.w[j].d[c];
        }
        state[wheelset_row(j, S_YQ_F, S_YQ_F_TRAIL) * pad + i] = yq_f[j][0];
        state[(wheelset_row(j, S_YQ_F, S_YQ_F_TRAIL) + 1u) * pad + i] = yq_f[j][1];
        state[wheelset_row(j, S_SY_BLOCK, S_SY_BLOCK_TRAIL) * pad + i] = sy_block[j];
    }
    state[S_WEAR_SQ * pad + i] = acc.wear_sq;
    state[S_ACCEL_SQ * pad + i] = acc.accel_sq;
    state[S_WEAR_C * pad + i] = acc.wear_c;
    state[S_ACCEL_C * pad + i] = acc.accel_c;
    state[S_MAX_ABS_Y * pad + i] = acc.max_abs_y;
    state[S_FLANGE_STEPS * pad + i] = acc.flange_steps;
    state[S_PEAK_FLANGE * pad + i] = acc.peak_flange;
    state[S_FLANGE_WEAR_SQ * pad + i] = acc.flange_wear_sq;
    state[S_FLANGE_WEAR_C * pad + i] = acc.flange_wear_c;
    state[S_MAX_YQ * pad + i] = max_yq;
    if VEHICLE_BOGIE {
        for (var c = 0u; c < 5u; c++) {
            state[(S_FRAME_Q + c) * pad + i] = st.frame_q[c];
            state[(S_FRAME_V + c) * pad + i] = st.frame_v[c];
        }
        state[S_WEAR_SQ_TRAIL * pad + i] = wear_trail.s;
        state[S_WEAR_C_TRAIL * pad + i] = wear_trail.c;
        state[S_FLANGE_WEAR_SQ_TRAIL * pad + i] = flange_wear_trail.s;
        state[S_FLANGE_WEAR_C_TRAIL * pad + i] = flange_wear_trail.c;
        for (var k = 0u; k < 18u; k++) {
            state[(S_BODY + k) * pad + i] = bodies[k];
        }
    }
    state[S_FAIL_VALUE * pad + i] = fail_value;
    status[T_FAIL_CODE * pad + i] = fail_code;
    status[T_FAIL_STEP * pad + i] = fail_step;
}
