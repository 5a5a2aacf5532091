// Test entry points, one kernel each, in place of step.wgsl: FASTSIM alone, the
// right-hand side alone and one RK4 step, so that each WGSL kernel can be held against its
// CPU twin (`f32` lanes) on its own (src/batch/gpu/twin.rs, tests/suite/gpu_twins.rs).
//
// One invocation per problem; `io` holds rows of `params.padded` lanes, inputs first, then
// the outputs that the entry writes (row layouts in src/batch/gpu/twin.rs, TWIN_* in the
// prelude). The bindings that the kernel files read (model, consts, nodes, tables) are the
// step module's (bindings.wgsl); each entry's pipeline uses only those it needs.

@group(0) @binding(10) var<storage, read_write> io: array<real>;

fn io_get(row: u32, i: u32) -> real {
    return io[row * params.padded + i];
}

fn io_set(row: u32, i: u32, v: real) {
    io[row * params.padded + i] = v;
}

// A state in TWIN_STATE_ROWS rows: q, v, then the Maxwell dampers' d.
fn io_state(row: u32, i: u32) -> State {
    var st: State;
    for (var c = 0u; c < 5u; c++) {
        st.q[c] = io_get(row + c, i);
        st.v[c] = io_get(row + 5u + c, i);
        st.d[c] = io_get(row + 10u + c, i);
    }
    return st;
}

fn io_set_state(row: u32, i: u32, st: State) {
    var s = st;
    for (var c = 0u; c < 5u; c++) {
        io_set(row + c, i, s.q[c]);
        io_set(row + 5u + c, i, s.v[c]);
        io_set(row + 10u + c, i, s.d[c]);
    }
}

// A vehicle in TWIN_VEHICLE_ROWS rows: the frame's q and v, then each wheelset's state.
fn io_vehicle(row: u32, i: u32) -> Vehicle {
    var v: Vehicle;
    for (var c = 0u; c < 5u; c++) {
        v.frame_q[c] = io_get(row + c, i);
        v.frame_v[c] = io_get(row + 5u + c, i);
    }
    for (var j = 0u; j < WHEELSETS; j++) {
        v.w[j] = io_state(row + 10u + TWIN_STATE_ROWS * j, i);
    }
    return v;
}

fn io_set_vehicle(row: u32, i: u32, veh: Vehicle) {
    var v = veh;
    for (var c = 0u; c < 5u; c++) {
        io_set(row + c, i, v.frame_q[c]);
        io_set(row + 5u + c, i, v.frame_v[c]);
    }
    for (var j = 0u; j < WHEELSETS; j++) {
        io_set_state(row + 10u + TWIN_STATE_ROWS * j, i, v.w[j]);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn twin_fastsim(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = lane_index(wid, lid);
    let p = TangentialProblem(
        io_get(0u, i), io_get(1u, i), io_get(2u, i), io_get(3u, i), io_get(4u, i),
        io_get(5u, i), io_get(6u, i), io_get(7u, i), io_get(8u, i), io_get(9u, i),
    );
    let f = fastsim(p);
    io_set(TWIN_FASTSIM_OUT, i, f.fx);
    io_set(TWIN_FASTSIM_OUT + 1u, i, f.fy);
    io_set(TWIN_FASTSIM_OUT + 2u, i, f.mz);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn twin_rhs(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = lane_index(wid, lid);
    let m = from_raw(model_raw(i, params.padded));
    let tr = TrackSample(
        array<real, 2>(io_get(0u, i), io_get(1u, i)),
        array<real, 2>(io_get(2u, i), io_get(3u, i)),
        io_get(4u, i),
        io_get(5u, i),
    );
    let res = rhs(m, tr, io_state(TWIN_RHS_STATE, i), lid);
    io_set_state(TWIN_RHS_OUT, i, res.d);
    var o = res.out;
    let k = TWIN_RHS_OUT + TWIN_STATE_ROWS;
    for (var w = 0u; w < 2u; w++) {
        io_set(k + w, i, o.normal[w]);
        io_set(k + 2u + 3u * w, i, o.creep[w].fx);
        io_set(k + 3u + 3u * w, i, o.creep[w].fy);
        io_set(k + 4u + 3u * w, i, o.creep[w].mz);
        io_set(k + 8u + w, i, o.wear[w]);
        io_set(k + 10u + w, i, o.yq[w]);
        io_set(k + 12u + w, i, o.flange_force[w]);
    }
    io_set(k + 14u, i, o.sum_y);
}

// One step of the module's vehicle model from t = 0 at the lane's model speed, on its
// realisation (row TWIN_RK4_OUT + TWIN_VEHICLE_ROWS).
@compute @workgroup_size(WORKGROUP_SIZE)
fn twin_rk4(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = lane_index(wid, lid);
    let m = from_raw(model_raw(i, params.padded));
    let realisation = u32(io_get(TWIN_RK4_OUT + TWIN_VEHICLE_ROWS, i));
    let st = io_vehicle(0u, i);
    let step = rk4_step(m, bogie_lanes(m), st, consts[C_DT], consts[C_SIXTH], realisation, m.raw.speed, real(0.0), lid);
    io_set_vehicle(TWIN_RK4_OUT, i, step.next);
}
