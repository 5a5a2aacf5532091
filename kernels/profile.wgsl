// Mirror of the `profile` geometry: the table lookup of src/dynamics/profile.rs and
// `profile_wheels` of src/dynamics/rhs.rs, same names, same order of operations. Joined
// only into the profile variant of the step module (`GEOMETRY_PROFILE`); the other
// variants get kernels/profile_none.wgsl.
//
// Buffer `profile`: [y0, 1/dy, n, flange_start], then the table, node-major:
// profile[PROFILE_HEADER + k * PROFILE_FIELDS + f] (field indices in the prelude).

@group(0) @binding(9) var<storage, read> profile: array<real>;

struct Located {
    k: u32,
    w: real,
}

// ProfileTable::locate: x = clamp((u − y0)/dy, 0, n − 1), k = min(⌊x⌋, n − 2), w = x − k.
fn profile_locate(u: real) -> Located {
    let n = u32(profile[2]);
    var x = clamp((u - profile[0]) * profile[1], real(0.0), real(n - 1u));
    x = select(x, real(0.0), x != x);
    let k = min(u32(x), n - 2u);
    return Located(k, x - real(k));
}

struct Sampled {
    v: real,
    d: real,
}

// ProfileTable::sample: value lo + (hi − lo) w and slope (hi − lo)/dy.
fn profile_sample(at: Located, f: u32) -> Sampled {
    let lo = profile[PROFILE_HEADER + at.k * PROFILE_FIELDS + f];
    let hi = profile[PROFILE_HEADER + (at.k + 1u) * PROFILE_FIELDS + f];
    let d = hi - lo;
    return Sampled(lo + d * at.w, d * profile[1]);
}

fn profile_value(at: Located, f: u32) -> real {
    return profile_sample(at, f).v;
}

fn profile_slot(wheel: u32, region: u32, quantity: u32) -> u32 {
    return 2u + (2u * wheel + region) * PQ_COUNT + quantity;
}

struct Wheels {
    sums: array<real, 5>,
    out: Outputs,
}

// One contact (wheel i, region) before its creep forces.
struct ProfileContact {
    cos: real,
    sin: real,
    arm: real,
    r: real,
    in_contact: bool,
}

fn profile_wheels(m: ModelLanes, tr_in: TrackSample, st: State, u: real, du: real, lid: u32) -> Wheels {
    let r = m.raw;
    var tr = tr_in;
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
    let at = profile_locate(u);
    let zs = profile_sample(at, PROFILE_Z0);
    let ps = profile_sample(at, PROFILE_PHI0);
    let dz = z - zs.v;
    let dphi = phi - ps.v;
    let dz_rate = vz - zs.d * du;
    let dphi_rate = vphi - ps.d * du;
    let approach = r.delta_stat / r.cos_d0;
    let floor = r.n_ref * HERTZ_FLOOR;
    var out: Outputs;
    // Problems in the order [tread L, tread R, flange L, flange R]: each creep_forces call
    // solves one region of both wheels.
    var probs: array<TangentialProblem, 4>;
    var cs: array<ProfileContact, 4>;
    for (var region = 0u; region < 2u; region++) {
        for (var i = 0u; i < 2u; i++) {
            let s = select(real(-1.0), real(1.0), i == 0u);
            let g = profile_sample(at, profile_slot(i, region, PQ_GAP));
            let cos = profile_value(at, profile_slot(i, region, PQ_COS));
            let arm = profile_value(at, profile_slot(i, region, PQ_ARM));
            let lift = dz + arm * dphi - tr.z[i] + g.v;
            let lift_rate = dz_rate + arm * dphi_rate - v * tr.dz[i] + g.d * du;
            let pen = (approach - lift) * cos;
            let in_contact = pen > zero;
            if region == 1u {
                out.flange_overlap[i] = s * u - profile[3];
            }
            let sin = profile_value(at, profile_slot(i, region, PQ_SIN));
            let dr = profile_value(at, profile_slot(i, region, PQ_DR));
            let k_hertz = profile_value(at, profile_slot(i, region, PQ_K));
            let dpos = lmax(pen, zero);
            let n_el = k_hertz * (dpos * sqrt(dpos));
            let normal = select(zero, lmax(n_el + r.c_normal * (-lift_rate * cos), zero), in_contact);
            let scale = cbrt(lmax(normal, floor));
            let a = profile_value(at, profile_slot(i, region, PQ_A1)) * scale;
            let b = profile_value(at, profile_slot(i, region, PQ_B1)) * scale;
            let rr = r.r0 + dr;
            let xi = vx * m.inv_speed - kappa * y - arm * (vpsi * m.inv_speed + kappa * r.cos_cant) - dr * m.inv_r0;
            let vz_point = vz + arm * vphi - v * tr.dz[i];
            let eta = ((vy - v * psi + rr * vphi) * cos + s * sin * vz_point) * m.inv_speed;
            let spin = (vpsi + yaw_rate_track) * cos * m.inv_speed + phi * cos * m.inv_r0 - s * sin * m.inv_r0;
            let l1 = a * profile_value(at, profile_slot(i, region, PQ_L1));
            let l2 = a * profile_value(at, profile_slot(i, region, PQ_L2));
            let l3 = a * profile_value(at, profile_slot(i, region, PQ_L3));
            probs[2u * region + i] = TangentialProblem(a, b, normal, xi, eta, spin, r.mu, l1, l2, l3);
            cs[2u * region + i] = ProfileContact(cos, sin, arm, rr, in_contact);
        }
    }
    let ft = creep_forces(probs[0], probs[1], lid);
    let ff = creep_forces(probs[2], probs[3], lid);
    var forces = array<CreepForces, 4>(ft[0], ft[1], ff[0], ff[1]);
    var sums = array<real, 5>(zero, zero, zero, zero, zero);
    for (var i = 0u; i < 2u; i++) {
        let s = select(real(-1.0), real(1.0), i == 0u);
        var wear = zero;
        var normal_sum = zero;
        var fy_wheel = zero;
        var fz_wheel = zero;
        for (var region = 0u; region < 2u; region++) {
            let j = 2u * region + i;
            let p = probs[j];
            let c = cs[j];
            let f0 = forces[j];
            let f = CreepForces(select(zero, f0.fx, c.in_contact), select(zero, f0.fy, c.in_contact),
                select(zero, f0.mz, c.in_contact));
            let fy_t = f.fy * c.cos - s * p.normal * c.sin;
            let fz_t = s * f.fy * c.sin + p.normal * c.cos;
            sums[0] += f.fx;
            sums[1] += fy_t;
            sums[2] += fz_t;
            fy_wheel += fy_t;
            fz_wheel += fz_t;
            sums[3] += c.arm * fz_t + c.r * fy_t;
            sums[4] += -c.arm * f.fx + c.cos * f.mz;
            let work = wear_number(f, p.xi, p.eta, p.spin);
            wear += work;
            normal_sum += p.normal;
            if region == 0u {
                out.xi[i] = p.xi;
                out.eta[i] = p.eta;
                out.spin[i] = p.spin;
                out.creep[i] = f;
            } else {
                out.flange_force[i] = fy_t;
                out.flange_wear[i] = work;
            }
        }
        out.normal[i] = normal_sum;
        out.wear[i] = wear;
        out.yq[i] = y_over_q(m, s, fy_wheel, fz_wheel);
    }
    return Wheels(sums, out);
}
