// Mirror of src/objectives/accumulate.rs: running sums of the objectives, each step's
// outputs at its start state, Kahan-compensated (no FMA on the CPU; see the note in
// src/batch/gpu/shaders.rs on contraction by GPU compilers).

struct Accumulators {
    wear_sq: real,
    accel_sq: real,
    wear_c: real,
    accel_c: real,
    max_abs_y: real,
    flange_steps: real,
    peak_flange: real,
    flange_wear_sq: real,
    flange_wear_c: real,
}

struct Kahan {
    s: real,
    c: real,
}

fn kahan_add(s: real, c: real, x: real) -> Kahan {
    let y = x - c;
    let t = s + y;
    return Kahan(t, (t - s) - y);
}

// `Accumulators::add_terms`: one step for an in-window lane: the wear integrand `w`, the
// comfort integrand `a2`, whether any wheel's flange touches, the largest flange force
// `f`, the flange's part of the wear integrand `fw` (the leading or only wheelset's) and
// the lateral displacement `y`.
fn accumulators_add_terms(acc: Accumulators, in_window: bool, w: real, a2: real, touching: bool, f: real, fw: real, y: real) -> Accumulators {
    var a = acc;
    let z = real(0.0);
    let kw = kahan_add(a.wear_sq, a.wear_c, select(z, w, in_window));
    a.wear_sq = kw.s;
    a.wear_c = kw.c;
    let ka = kahan_add(a.accel_sq, a.accel_c, select(z, a2, in_window));
    a.accel_sq = ka.s;
    a.accel_c = ka.c;
    a.max_abs_y = select(a.max_abs_y, lmax(a.max_abs_y, abs(y)), in_window);
    a.flange_steps += select(z, real(1.0), in_window & touching);
    a.peak_flange = select(a.peak_flange, lmax(a.peak_flange, f), in_window);
    let kf = kahan_add(a.flange_wear_sq, a.flange_wear_c, select(z, fw, in_window));
    a.flange_wear_sq = kf.s;
    a.flange_wear_c = kf.c;
    return a;
}

// ½ (T_L² + T_R²) of one wheelset's wear numbers (the wear integrand; `wear` of sim::run).
fn wear_sq(out: Outputs) -> real {
    return real(0.5) * (out.wear[0] * out.wear[0] + out.wear[1] * out.wear[1]);
}

// `flange_wear_sq`: the flange's part of a wheelset's wear integrand.
fn flange_wear_sq(out: Outputs) -> real {
    return real(0.5) * (out.flange_wear[0] * out.flange_wear[0] + out.flange_wear[1] * out.flange_wear[1]);
}

// Whether a wheelset's flange touches on either wheel, and its largest flange force.
fn flange_touching(out: Outputs) -> bool {
    let z = real(0.0);
    return (out.flange_overlap[0] > z) | (out.flange_overlap[1] > z);
}

fn flange_force_max(out: Outputs) -> real {
    return lmax(abs(out.flange_force[0]), abs(out.flange_force[1]));
}

// `Accumulators::add`: one step of the wheelset model.
fn accumulators_add(acc: Accumulators, in_window: bool, out: Outputs, y: real) -> Accumulators {
    let ax = out.accel[0];
    let ay = out.accel[1];
    let az = out.accel[2];
    let a2 = ax * ax + ay * ay + az * az;
    return accumulators_add_terms(acc, in_window, wear_sq(out), a2, flange_touching(out), flange_force_max(out), flange_wear_sq(out), y);
}
