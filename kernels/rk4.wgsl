// Mirror of src/dynamics/rk4.rs: classical fixed-step RK4 of either vehicle model around
// one call site of `vehicle_rhs`. The state is a `Vehicle` in both models: the wheelset
// model (`VEHICLE_BOGIE` false in the prelude, `WHEELSETS` = 1) integrates `w[0]` alone,
// with the operations of its own right-hand side. The track source of the CPU
// (`TrackSource::sample(offset, x, wheelset)`) is `sample_track` at t + offset for this
// invocation's realisation, initial speed and ramp, the trailing wheelset a wheelbase 2a
// behind the leading one.

// `vehicle_rhs`: either model's right-hand side. The bogie evaluates each wheelset's
// contact at one call site, in a loop over the wheelsets, then its motion; the wheelset
// model is its own right-hand side (`rhs`, the same operations as the CPU's
// `ground_suspension` + `wheelset_motion` after the contact). Unlike the CPU loop, the
// two paths are separate: a module holds only its own model's (`VEHICLE_BOGIE` is a
// constant), and the wheelset model's then holds no array of contacts, which on
// lavapipe cost it 12–25 % of its speed.
fn vehicle_rhs(m: ModelLanes, b: BogieLanes, st_in: Vehicle, realisation: u32, speed: real, t: real, lid: u32) -> VehicleDerivative {
    var st = st_in;
    if VEHICLE_BOGIE {
        var contacts: array<Contact, WHEELSETS>;
        for (var j = 0u; j < WHEELSETS; j++) {
            let w = st.w[j];
            let behind = select(real(2.0) * b.a, real(0.0), j == 0u);
            let tr = sample_track(realisation, speed, m.raw.speed_ramp, m.raw.ramp_start, t, w.q[0], behind);
            contacts[j] = contact_sums(m, tr, w, lid);
        }
        return bogie_motion(m, b, st, contacts);
    }
    let w = st.w[0];
    let tr = sample_track(realisation, speed, m.raw.speed_ramp, m.raw.ramp_start, t, w.q[0], real(0.0));
    let res = rhs(m, tr, w, lid);
    var d: Vehicle;
    d.w[0] = res.d;
    var outs: array<Outputs, WHEELSETS>;
    outs[0] = res.out;
    return VehicleDerivative(d, outs);
}

// `BogieState::axpy_bodies`: st + h · d over the bodies the model has (the rest copied).
// It also serves as the CPU's `add_scaled` (sum += w · d: the same sums, bit for bit).
fn axpy_bodies(st: Vehicle, h: real, d: Vehicle) -> Vehicle {
    var r = st;
    r.w[0] = axpy(st.w[0], h, d.w[0]);
    if VEHICLE_BOGIE {
        r.w[TRAILING] = axpy(st.w[TRAILING], h, d.w[TRAILING]);
        var a = st;
        var b = d;
        for (var i = 0u; i < 5u; i++) {
            r.frame_q[i] = a.frame_q[i] + h * b.frame_q[i];
            r.frame_v[i] = a.frame_v[i] + h * b.frame_v[i];
        }
    }
    return r;
}

struct Step {
    next: Vehicle,
    // The outputs of the first stage (the state at the start of the step), which feed
    // the objectives, and its derivative (the frame's accelerations feed the bogie's Γc).
    out: array<Outputs, WHEELSETS>,
    k1_frame_v: array<real, 5>,
}

fn rk4_step(m: ModelLanes, b: BogieLanes, st: Vehicle, dt: real, sixth: real, realisation: u32, speed: real, t: real, lid: u32) -> Step {
    // Stage k evaluates at st + C[k] dt · k_{k−1}, time offset C[k] dt; weights 1, 2, 2, 1.
    var k_prev: Vehicle;
    var sum: Vehicle;
    var first: array<Outputs, WHEELSETS>;
    var k1_frame_v: array<real, 5>;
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
            k1_frame_v = k.frame_v;
        } else {
            sum = axpy_bodies(sum, select(real(2.0), real(1.0), s == 3u), k);
        }
        k_prev = k;
    }
    return Step(axpy_bodies(st, sixth, sum), first, k1_frame_v);
}
