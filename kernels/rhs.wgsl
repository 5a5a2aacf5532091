// Mirror of src/dynamics/rhs.rs (and `State` of src/dynamics/mod.rs): the right-hand side
// of the 5-DOF wheelset, same names, same order of operations.

// q = [x, y, z, ψ, φ], v = their rates, d = the Maxwell dampers' force sums
// [x, y, z, φ, ψ] (`State::d`; zero and constant for rigid dampers).
struct State {
    q: array<real, 5>,
    v: array<real, 5>,
    d: array<real, 5>,
}

struct TrackSample {
    z: array<real, 2>,
    dz: array<real, 2>,
    y: real,
    dy: real,
}

struct Outputs {
    xi: array<real, 2>,
    eta: array<real, 2>,
    spin: array<real, 2>,
    normal: array<real, 2>,
    creep: array<CreepForces, 2>,
    wear: array<real, 2>,
    flange_overlap: array<real, 2>,
    flange_force: array<real, 2>,
    // The flange's part of `wear` (its creep work): flange friction in the paper and
    // conicity geometries, the flange contact's FASTSIM work in the profile one.
    flange_wear: array<real, 2>,
    sum_y: real,
    accel: array<real, 3>,
    yq: array<real, 2>,
}

// `y_over_q` of src/dynamics/rhs.rs: Y towards the track centre over Q, per wheel σ, with Q
// floored at YQ_FLOOR (from the prelude) of the static wheel load.
fn y_over_q(m: ModelLanes, s: real, fy: real, fz: real) -> real {
    return -(s * fy) / lmax(fz, m.raw.n_ref * YQ_FLOOR);
}

struct Derivative {
    d: State,
    out: Outputs,
}

// State::axpy: self + h · d.
fn axpy(st: State, h: real, d: State) -> State {
    var r = st;
    var a = st;
    var b = d;
    for (var i = 0u; i < 5u; i++) {
        r.q[i] = a.q[i] + h * b.q[i];
        r.v[i] = a.v[i] + h * b.v[i];
        r.d[i] = a.d[i] + h * b.d[i];
    }
    return r;
}

// `flange_friction` of src/dynamics/rhs.rs: the friction of a flange pressed with `push`
// (N) sliding with the creepages `xi` (longitudinal, at the flange radius) and `zeta`
// (vertical): Kalker's linear force of the tread's ellipse scaled to the flange load,
// saturated as Vermeulen & Johnson (1964) at μ_f push; its creep work |fx ξ + fz ζ|.
struct FlangeFriction {
    fx: real,
    fz: real,
    wear: real,
}

fn flange_friction(m: ModelLanes, push: real, xi: real, zeta: real) -> FlangeFriction {
    let r = m.raw;
    let zero = real(0.0);
    let cap = r.flange_mu * push;
    let scale = cbrt(lmax(push * m.inv_n_ref, HERTZ_FLOOR));
    let ab = real(8.0 / 3.0) * r.a_ref * r.b_ref * scale * scale;
    let lin_x = ab / r.l1_per_a * xi;
    let lin_z = ab / r.l2_per_a * zeta;
    let lin = sqrt(lin_x * lin_x + lin_z * lin_z);
    let u = lin / lmax(cap, FLANGE_CAP_FLOOR);
    let three = real(3.0);
    let third = real(1.0 / 3.0);
    let ratio = select(real(1.0) / u, real(1.0) - u * third + u * u * real(1.0 / 27.0), u < three);
    let on = cap > zero;
    let fx = select(zero, -(ratio * lin_x), on);
    let fz = select(zero, -(ratio * lin_z), on);
    return FlangeFriction(fx, fz, abs(fx * xi + fz * zeta));
}

// `contact_sums` of src/dynamics/rhs.rs: the wheel–rail forces on one wheelset at `st`
// (its own track frame), [Fx, Fy, Fz, Mx, Mz], and the outputs with ΣY set. `lid`: the
// invocation's index in its workgroup, for the strip-parallel mapping.
struct Contact {
    sums: array<real, 5>,
    out: Outputs,
}

fn contact_sums(m: ModelLanes, tr_in: TrackSample, st: State, lid: u32) -> Contact {
    let r = m.raw;
    var tr = tr_in;
    let x = st.q[0];
    let y = st.q[1];
    let z = st.q[2];
    let psi = st.q[3];
    let phi = st.q[4];
    let vx = st.v[0];
    let vy = st.v[1];
    let vz = st.v[2];
    let vpsi = st.v[3];
    let vphi = st.v[4];
    let zero = real(0.0);
    let v = r.speed;
    let kappa = r.curvature;
    let yaw_rate_track = kappa * v * r.cos_cant;

    var out: Outputs;
    var fx_sum = zero;
    var fy_sum = zero;
    var fz_sum = zero;
    var mx_sum = zero;
    var mz_sum = zero;
    let rel_y = y - tr.y;
    let rel_vy = vy - v * tr.dy;
    if GEOMETRY_PROFILE {
        // kernels/profile.wgsl (`profile_wheels` of src/dynamics/rhs.rs).
        let w = profile_wheels(m, tr, st, rel_y, rel_vy, lid);
        out = w.out;
        fx_sum = w.sums[0];
        fy_sum = w.sums[1];
        fz_sum = w.sums[2];
        mx_sum = w.sums[3];
        mz_sum = w.sums[4];
    } else {
        // The wheel loop of the CPU, split around the creep forces so that a mapping can solve
        // both wheels' FASTSIM problems together (`creep_forces`, kernels/creep_*.wgsl). No
        // sum crosses the split: every quantity is computed by the same operations in the
        // same order as in the single loop of src/dynamics/rhs.rs.
        var probs: array<TangentialProblem, 2>;
        for (var i = 0u; i < 2u; i++) {
            let s = select(real(-1.0), real(1.0), i == 0u);
            let sa0 = s * r.a0;
            // Normal problem: penetration along the contact normal and its rate.
            let cone = s * r.conicity;
            let lift = z + sa0 * phi - tr.z[i] - cone * rel_y;
            let lift_rate = vz + sa0 * vphi - v * tr.dz[i] - cone * rel_vy;
            let delta = r.delta_stat - lift * r.cos_d0;
            let delta_rate = -lift_rate * r.cos_d0;
            let dpos = lmax(delta, zero);
            let n_el = r.k_hertz * (dpos * sqrt(dpos));
            let in_contact = delta > zero;
            let normal = select(zero, lmax(n_el + r.c_normal * delta_rate, zero), in_contact);
            // Hertz ellipse scaled from the reference load: a, b ∝ N^{1/3}.
            let scale = cbrt(lmax(normal * m.inv_n_ref, HERTZ_FLOOR));
            let a = r.a_ref * scale;
            let b = r.b_ref * scale;
            let xi = vx * m.inv_speed - kappa * y - sa0 * (vpsi * m.inv_speed + kappa * r.cos_cant)
                - cone * rel_y * m.inv_r0;
            let eta = ((vy - v * psi + r.r0 * vphi) * r.cos_d0 + s * r.sin_d0 * lift_rate) * m.inv_speed;
            let spin = (vpsi + yaw_rate_track) * r.cos_d0 * m.inv_speed + phi * r.cos_d0 * m.inv_r0
                - s * r.sin_d0 * m.inv_r0;
            probs[i] = TangentialProblem(a, b, normal, xi, eta, spin, r.mu, a * r.l1_per_a, a * r.l2_per_a, a * r.l3_per_a);
        }
        var forces = creep_forces(probs[0], probs[1], lid);
        for (var i = 0u; i < 2u; i++) {
            let s = select(real(-1.0), real(1.0), i == 0u);
            let sa0 = s * r.a0;
            let p = probs[i];
            let normal = p.normal;
            let f = forces[i];
            // Contact-frame forces into the track frame.
            let fy_t = f.fy * r.cos_d0 - s * normal * r.sin_d0;
            let fz_t = s * f.fy * r.sin_d0 + normal * r.cos_d0;
            // Flange: a one-sided spring-damper on the wheel–rail relative lateral position.
            let overlap = s * rel_y - r.flange_gap;
            let overlap_rate = s * rel_vy;
            let push = lmax(r.flange_k * overlap + r.flange_c * overlap_rate, zero);
            let touching = overlap > zero;
            let flange = select(zero, -s * push, touching);
            let fy_wheel = fy_t + flange;
            var wear = wear_number(f, p.xi, p.eta, p.spin);
            var fx_wheel = f.fx;
            var fz_wheel = fz_t;
            var mx = sa0 * fz_t + r.r0 * fy_wheel;
            // Flange friction: per lane here, which is the CPU's uniform branch lane by lane
            // (a lane that does not rub adds exact zeros there).
            if touching & (r.flange_mu > zero) {
                let zeta = (vz + sa0 * vphi - v * tr.dz[i]) * m.inv_speed;
                let ff = flange_friction(m, push, p.xi - r.flange_dr * m.inv_r0, zeta);
                fx_wheel += ff.fx;
                fz_wheel += ff.fz;
                mx += sa0 * ff.fz;
                wear += ff.wear;
                out.flange_wear[i] = ff.wear;
            }
            fx_sum += fx_wheel;
            fy_sum += fy_wheel;
            fz_sum += fz_wheel;
            mx_sum += mx;
            mz_sum += -sa0 * fx_wheel + r.cos_d0 * f.mz;
            out.xi[i] = p.xi;
            out.eta[i] = p.eta;
            out.spin[i] = p.spin;
            out.normal[i] = normal;
            out.wear[i] = wear;
            out.creep[i] = f;
            out.flange_overlap[i] = overlap;
            out.flange_force[i] = flange;
            out.yq[i] = y_over_q(m, s, fy_wheel, fz_wheel);
        }
    }
    // ΣY before the suspension terms: creep, normal and flange parts, as a force on the track.
    out.sum_y = -fy_sum;
    return Contact(array<real, 5>(fx_sum, fy_sum, fz_sum, mx_sum, mz_sum), out);
}

// `damper_sums` of src/dynamics/rhs.rs: the primary dampers' sums for the relative rates
// `g` = [ẋ, ẏ, ż, φ̇, ψ̇] across them (the moments' b_s² applied by the caller) and the
// rates of the Maxwell states `sd`: a rigid damper's sum is C g, a Maxwell damper's its
// state D, with Ḋ = r (C g − D).
struct Dampers {
    c: array<real, 5>,
    dd: array<real, 5>,
}

fn damper_sums(m: ModelLanes, sd_in: array<real, 5>, g_in: array<real, 5>) -> Dampers {
    let r = m.raw;
    let zero = real(0.0);
    var sd = sd_in;
    var g = g_in;
    var coeff = array<real, 5>(r.cx2, r.cy2, r.cz2, r.cz2, r.cx2);
    var rate = array<real, 5>(r.maxwell_rate_x, r.maxwell_rate_y, r.maxwell_rate_z, r.maxwell_rate_z, r.maxwell_rate_x);
    var c: array<real, 5>;
    var dd: array<real, 5>;
    for (var k = 0u; k < 5u; k++) {
        let rigid = coeff[k] * g[k];
        let series = rate[k] > zero;
        c[k] = select(rigid, sd[k], series);
        dd[k] = select(zero, rate[k] * (rigid - sd[k]), series);
    }
    return Dampers(c, dd);
}

// `ground_suspension` of src/dynamics/rhs.rs: the wheelset model's primary suspension to
// the frame held on the track, added to `sums`; returns the Maxwell states' rates.
fn ground_suspension(m: ModelLanes, st: State, sums: ptr<function, array<real, 5>>) -> array<real, 5> {
    let r = m.raw;
    let x = st.q[0];
    let y = st.q[1];
    let z = st.q[2];
    let psi = st.q[3];
    let phi = st.q[4];
    let dm = damper_sums(m, st.d, array<real, 5>(st.v[0], st.v[1], st.v[2], st.v[4], st.v[3]));
    var c = dm.c;
    (*sums)[0] -= r.kx2 * x + c[0];
    (*sums)[1] -= r.ky2 * y + c[1];
    (*sums)[2] -= r.kz2 * z + c[2];
    (*sums)[3] -= r.arm2 * (r.kz2 * phi + c[3]);
    (*sums)[4] -= r.arm2 * (r.kx2 * psi + c[4]);
    return dm.dd;
}

// `wheelset_motion` of src/dynamics/rhs.rs: the wheelset's time derivative in its track
// frame under the total forces `sums` (contact and suspension; the load W and gravity
// added here), its translational accelerations into `out.accel`; the Maxwell states'
// rates are the caller's (zero here).
fn wheelset_motion(m: ModelLanes, st: State, sums: array<real, 5>, out: ptr<function, Outputs>) -> State {
    let r = m.raw;
    let y = st.q[1];
    let vy = st.v[1];
    let vpsi = st.v[3];
    let vphi = st.v[4];
    let fx_sum = sums[0];
    let fy_sum = sums[1];
    let fz_sum = sums[2];
    let mx_sum = sums[3];
    let mz_sum = sums[4];
    let v = r.speed;
    let kappa = r.curvature;
    let yaw_rate_track = kappa * v * r.cos_cant;
    let one = real(1.0);
    let ky = one - kappa * y;
    let ax = (fx_sum * m.inv_mass + real(2.0) * kappa * v * vy) / ky;
    let ay = fy_sum * m.inv_mass + r.gravity * r.sin_cant - kappa * v * v * r.cos_cant;
    let az = (fz_sum - r.load) * m.inv_mass - r.gravity * r.cos_cant - kappa * v * v * r.sin_cant;
    let aphi = (mx_sum + r.iyy_omega * (vpsi + yaw_rate_track)) * m.inv_ixx;
    let apsi = (mz_sum - r.iyy_omega * vphi) * m.inv_izz;
    (*out).accel = array<real, 3>(ax, ay, az);
    var d: State;
    d.q = st.v;
    d.v = array<real, 5>(ax, ay, az, apsi, aphi);
    return d;
}

// `rhs` of src/dynamics/rhs.rs: the wheelset model's right-hand side alone (the twin
// tests' entry; the step loop goes through `vehicle_rhs`, kernels/rk4.wgsl).
fn rhs(m: ModelLanes, tr: TrackSample, st: State, lid: u32) -> Derivative {
    let c = contact_sums(m, tr, st, lid);
    var sums = c.sums;
    var out = c.out;
    let dd = ground_suspension(m, st, &sums);
    var d = wheelset_motion(m, st, sums, &out);
    d.d = dd;
    return Derivative(d, out);
}
