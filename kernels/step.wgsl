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
//   state[S_* * padded + i]   q, v, accumulators, fail value, Kahan terms, ΣY block, real
//   status[T_* * padded + i]  fail code (`layout::FailCode`: 0 ok, 1..=5 non-finite
//                             x/y/z/ψ/φ, 6/7 derailed left/right, 8/9 Nadal left/right)
//                             and fail step, u32
//   record[j * padded + i]    ΣY block sums (not yet divided by record_every) of the
//                             dispatch's record blocks j = 0 .. n_count / record_every

// The uniform block and the read-only bindings 0–3 and 5 are in bindings.wgsl.
@group(0) @binding(4) var<storage, read> lanes: array<u32>;
@group(0) @binding(6) var<storage, read_write> state: array<real>;
@group(0) @binding(7) var<storage, read_write> status: array<u32>;
@group(0) @binding(8) var<storage, read_write> record: array<real>;

// Every invocation of a workgroup reaches the same barriers (kernels/creep_strips.wgsl):
// no early return, the step always runs and only its results are masked, as the CPU
// lanes are. `padded` is a multiple of the lanes per workgroup, so every lane is real.
@compute @workgroup_size(WORKGROUP_SIZE)
fn run_steps(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = lane_index(wid, lid);
    let pad = params.padded;
    let writer = is_writer(lid);
    let m = from_raw(model_raw(i, pad));
    let dt = consts[C_DT];
    let sixth = consts[C_SIXTH];
    let n0 = lanes[L_N0 * pad + i];
    let n1 = lanes[L_N1 * pad + i];
    let n_end = lanes[L_N_END * pad + i];
    let realisation = lanes[L_TRACK * pad + i];
    let speed = m.raw.speed;
    let every = params.record_every;

    var st: State;
    for (var c = 0u; c < 5u; c++) {
        st.q[c] = state[(S_Q + c) * pad + i];
        st.v[c] = state[(S_V + c) * pad + i];
        st.d[c] = state[(S_DAMPER + c) * pad + i];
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
    var sy_block = state[S_SY_BLOCK * pad + i];
    var max_yq = state[S_MAX_YQ * pad + i];
    var yq_f = array<real, 2>(state[S_YQ_F * pad + i], state[(S_YQ_F + 1u) * pad + i]);
    var fail_value = state[S_FAIL_VALUE * pad + i];
    var fail_code = status[T_FAIL_CODE * pad + i];
    var fail_step = status[T_FAIL_STEP * pad + i];

    for (var j = 0u; j < params.n_count; j++) {
        let n = params.n_start + j;
        let running = (n < n_end) & (fail_code == FAIL_OK);
        let t = real(n) * dt;
        let ms = model_at_time(m, t);
        let stepped = rk4_step(ms, st, dt, sixth, realisation, speed, t, lid);
        if running {
            let in_window = (n >= n0) & (n < n1);
            acc = accumulators_add(acc, in_window, stepped.out, st.q[1]);
            sy_block += stepped.out.sum_y;
            // Y/Q through a first-order low-pass of time constant YQ_FILTER_LENGTH / V.
            let alpha = lmin(dt / YQ_FILTER_LENGTH * ms.raw.speed, real(1.0));
            for (var w = 0u; w < 2u; w++) {
                yq_f[w] = yq_f[w] + alpha * (stepped.out.yq[w] - yq_f[w]);
            }
            if in_window {
                max_yq = lmax(max_yq, lmax(yq_f[0], yq_f[1]));
            }
            // Failure: the flange overlap beyond the derailment limit (left first), Y/Q
            // beyond Nadal's limit in the window, or a non-finite state. A failed lane keeps
            // its last finite state.
            let ov0 = stepped.out.flange_overlap[0];
            let ov1 = stepped.out.flange_overlap[1];
            let limit = m.raw.derail_overlap;
            let nad0 = in_window & (yq_f[0] > m.raw.nadal_limit);
            let nad1 = in_window & (yq_f[1] > m.raw.nadal_limit);
            let bad_component = first_non_finite(stepped.next);
            if (ov0 > limit) | (ov1 > limit) | nad0 | nad1 | (bad_component != 0u) {
                let nadal_code = select(select(bad_component, FAIL_NADAL_RIGHT, nad1), FAIL_NADAL_LEFT, nad0);
                let nadal_value = select(select(real(0.0), yq_f[1], nad1), yq_f[0], nad0);
                fail_code = select(select(nadal_code, FAIL_DERAILED_RIGHT, ov1 > limit), FAIL_DERAILED_LEFT, ov0 > limit);
                fail_value = select(select(nadal_value, ov1, ov1 > limit), ov0, ov0 > limit);
                fail_step = n;
            } else {
                st = stepped.next;
            }
        }
        if (n + 1u) % every == 0u {
            if writer {
                record[((j + 1u) / every - 1u) * pad + i] = sy_block;
            }
            sy_block = real(0.0);
        }
    }

    if !writer {
        return;
    }
    for (var c = 0u; c < 5u; c++) {
        state[(S_Q + c) * pad + i] = st.q[c];
        state[(S_V + c) * pad + i] = st.v[c];
        state[(S_DAMPER + c) * pad + i] = st.d[c];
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
    state[S_SY_BLOCK * pad + i] = sy_block;
    state[S_MAX_YQ * pad + i] = max_yq;
    state[S_YQ_F * pad + i] = yq_f[0];
    state[(S_YQ_F + 1u) * pad + i] = yq_f[1];
    state[S_FAIL_VALUE * pad + i] = fail_value;
    status[T_FAIL_CODE * pad + i] = fail_code;
    status[T_FAIL_STEP * pad + i] = fail_step;
}
