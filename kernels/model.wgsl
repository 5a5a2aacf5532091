// Mirror of `ModelLanes` in src/dynamics/model.rs: the raw per-lane constants
// (`ModelRaw`, generated into the prelude from `ModelScalars::FIELDS`, so the field list
// cannot drift) plus the derived reciprocals, computed in `real` as the CPU computes them
// in the lane type.

struct ModelLanes {
    raw: ModelRaw,
    inv_mass: real,
    inv_ixx: real,
    inv_izz: real,
    inv_speed: real,
    inv_r0: real,
    inv_n_ref: real,
}

// `ModelLanes::at_time`: the speed-dependent constants at time t under the lane's speed
// ramp (unchanged without one).
fn model_at_time(m: ModelLanes, t: real) -> ModelLanes {
    var r = m;
    if m.raw.speed_ramp != real(0.0) {
        let tau = lmax(t - m.raw.ramp_start, real(0.0));
        let v = m.raw.speed + m.raw.speed_ramp * tau;
        r.raw.speed = v;
        r.inv_speed = real(1.0) / v;
        r.raw.iyy_omega = m.raw.iyy_omega * v / m.raw.speed;
    }
    return r;
}

fn from_raw(raw: ModelRaw) -> ModelLanes {
    let one = real(1.0);
    return ModelLanes(
        raw,
        one / raw.mass,
        one / raw.ixx,
        one / raw.izz,
        one / raw.speed,
        one / raw.r0,
        one / raw.n_ref,
    );
}
