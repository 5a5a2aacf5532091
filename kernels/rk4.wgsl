// Mirror of src/dynamics/rk4.rs: classical fixed-step RK4 of either vehicle model around
// one call site of `vehicle_rhs`. The state is a `Vehicle` in both models: the wheelset
// model (`VEHICLE_BOGIE` false in the prelude, `WHEELSETS` = 1) integrates `w[0]` alone,
// with the operations of its own right-hand side. The track source of the CPU
// (`TrackSource::sample(offset, x, wheelset)`) is `sample_track` at t + offset for this
// invocation's realisation, initial speed and ramp, the trailing wheelset a wheelbase 2a
// behind the leading one.

// `vehicle_rhs`: each wheelset's contact at one call site, in a loop over the wheelsets,
// then the bogie's motion or the wheelset model's suspension and motion.
fn vehicle_rhs(m: ModelLanes, b: BogieLanes, st_in: Vehicle, realisation: u32, speed: real, t: real, lid: u32) -> VehicleDerivative {
    var st = st_in;
    var contacts: array<Contact, 2>;
    for (var j = 0u; j < WHEELSETS; j++) {
        let w = st.w[j];
        let behind = select(real(2.0) * b.a, real(0.0), j == 0u);
        let tr = sample_track(realisation, speed, m.raw.speed_ramp, m.raw.ramp_start, t, w.q[0], behind);
        contacts[j] = contact_sums(m, tr, w, lid);
    }
    if VEHICLE_BOGIE {
        return bogie_motion(m, b, st, contacts);
    }
    var sums = contacts[0].sums;
    var out = contacts[0].out;
    let w = st.w[0];
    let dd = ground_suspension(m, w, &sums);
    var d: Vehicle;
    var dw = wheelset_motion(m, w, sums, &out);
    dw.d = dd;
    d.w[0] = dw;
    return VehicleDerivative(d, array<Outputs, 2>(out, contacts[1].out));
}

// `BogieState::axpy_bodies`: st + h · d over the bodies the model has (the rest copied).
fn axpy_bodies(st: Vehicle, h: real, d: Vehicle) -> Vehicle {
    var r = st;
    for (var j = 0u; j < WHEELSETS; j++) {
        r.w[j] = axpy(st.w[j], h, d.w[j]);
    }
    if VEHICLE_BOGIE {
        var a = st;
        var b = d;
        for (var i = 0u; i < 5u; i++) {
            r.frame_q[i] = a.frame_q[i] + h * b.frame_q[i];
            r.frame_v[i] = a.frame_v[i] + h * b.frame_v[i];
        }
    }
    return r;
}

// `BogieState::add_scaled`: sum += w · d over the bodies the model has.
fn add_scaled(sum: ptr<function, Vehicle>, w: real, d_in: Vehicle) {
    var d = d_in;
    for (var j = 0u; j < WHEELSETS; j++) {
        for (var i = 0u; i < 5u; i++) {
            (*sum).w[j].q[i] += w * d.w[j].q[i];
            (*sum).w[j].v[i] += w * d.w[j].v[i];
            (*sum).w[j].d[i] += w * d.w[j].d[i];
        }
    }
    if VEHICLE_BOGIE {
        for (var i = 0u; i < 5u; i++) {
            (*sum).frame_q[i] += w * d.frame_q[i];
            (*sum).frame_v[i] += w * d.frame_v[i];
        }
    }
}

struct Step {
    next: Vehicle,
    // The outputs of the first stage (the state at the start of the step), which feed
    // the objectives, and its derivative (the frame's accelerations feed the bogie's Γc).
    out: array<Outputs, 2>,
    k1: Vehicle,
}

fn rk4_step(m: ModelLanes, b: BogieLanes, st: Vehicle, dt: real, sixth: real, realisation: u32, speed: real, t: real, lid: u32) -> Step {
    // Stage k evaluates at st + C[k] dt · k_{k−1}, time offset C[k] dt; weights 1, 2, 2, 1.
    var k_prev: Vehicle;
    var sum: Vehicle;
    var first: array<Outputs, 2>;
    var k1: Vehicle;
    for (var s = 0u; s < 4u; s++) {
        let c = select(select(real(0.5), real(1.0), s == 3u), real(0.0), s == 0u);
        let cdt = c * dt;
        var stage = st;
        if s != 0u {
            stage = axpy_bodies(st, cdt, k_prev);
        }
        let res = vehicle_rhs(m, b, stage, realisation, speed, t + cdt, lid);
        let k = res.d;
        if s == 0u {
            first = res.out;
            sum = k;
            k1 = k;
        } else {
            add_scaled(&sum, select(real(2.0), real(1.0), s == 3u), k);
        }
        k_prev = k;
    }
    return Step(axpy_bodies(st, sixth, sum), first, k1);
}
