// Mirror of src/dynamics/rk4.rs: classical fixed-step RK4 around one call site of `rhs`.
// The track source of the CPU (`TrackSource::sample(offset, x)`) is `sample_track` at
// t + offset for this invocation's realisation, initial speed and ramp.

struct Step {
    next: State,
    out: Outputs,
}

fn rk4_step(m: ModelLanes, st: State, dt: real, sixth: real, realisation: u32, speed: real, t: real, lid: u32) -> Step {
    // Stage k evaluates at st + C[k] dt · k_{k−1}, time offset C[k] dt; weights 1, 2, 2, 1.
    var k_prev: State;
    var sum: State;
    var first: Outputs;
    for (var s = 0u; s < 4u; s++) {
        let c = select(select(real(0.5), real(1.0), s == 3u), real(0.0), s == 0u);
        let cdt = c * dt;
        var stage = st;
        if s != 0u {
            stage = axpy(st, cdt, k_prev);
        }
        let tr = sample_track(realisation, speed, m.raw.speed_ramp, m.raw.ramp_start, t + cdt, stage.q[0]);
        let res = rhs(m, tr, stage, lid);
        var k = res.d;
        if s == 0u {
            first = res.out;
            sum = k;
        } else {
            let w = select(real(2.0), real(1.0), s == 3u);
            for (var i = 0u; i < 5u; i++) {
                sum.q[i] += w * k.q[i];
                sum.v[i] += w * k.v[i];
                sum.d[i] += w * k.d[i];
            }
        }
        k_prev = k;
    }
    var r = st;
    var a = st;
    for (var i = 0u; i < 5u; i++) {
        r.q[i] = a.q[i] + sixth * sum.q[i];
        r.v[i] = a.v[i] + sixth * sum.v[i];
        r.d[i] = a.d[i] + sixth * sum.d[i];
    }
    return Step(r, first);
}
