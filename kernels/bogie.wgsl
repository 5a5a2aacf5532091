// Mirror of src/dynamics/bogie.rs: the bogie (issue 19), two wheelsets in a free frame, the
// paper's primary at the four axle boxes, a secondary from the frame to a carbody held on
// the track. Same names, same order of operations (the coordinates and the box
// deflections are derived in docs/model.md §10 and the Rust module's header).
//
// The wheelset model's step module carries this file too (one rk4.wgsl serves both,
// `VEHICLE_BOGIE` from the prelude decides at compile time); it never calls
// `bogie_motion` there.

// `BogieLanes` of src/dynamics/bogie.rs, from the lane's model constants (`from_model`).
struct BogieLanes {
    inv_mass: real,
    inv_ixx: real,
    inv_iyy: real,
    inv_izz: real,
    a: real,
    kx2s: real,
    ky2s: real,
    kz2s: real,
    cy2s: real,
    cz2s: real,
    arm2s: real,
    yaw_damping: real,
}

fn bogie_lanes(m: ModelLanes) -> BogieLanes {
    let r = m.raw;
    let one = real(1.0);
    return BogieLanes(
        one / r.frame_mass,
        one / r.frame_ixx,
        one / r.frame_iyy,
        one / r.frame_izz,
        r.semi_wheelbase,
        r.sec_kx2,
        r.sec_ky2,
        r.sec_kz2,
        r.sec_cy2,
        r.sec_cz2,
        r.sec_arm2,
        r.yaw_damping,
    );
}

// `BogieState`: the frame's [y, z, roll, pitch, yaw] and rates, and each wheelset's
// `State` (leading first): WHEELSETS of them, so that the wheelset model's module carries
// one (its frame is never read there).
struct Vehicle {
    frame_q: array<real, 5>,
    frame_v: array<real, 5>,
    w: array<State, WHEELSETS>,
}

// The trailing wheelset's index in `Vehicle::w` (0 in the wheelset model's module, where
// the code that reads it is never run).
const TRAILING: u32 = WHEELSETS - 1u;

struct VehicleDerivative {
    d: Vehicle,
    out: array<Outputs, WHEELSETS>,
}

// `WHEELSET_SIDE[j]`: the leading wheelset ahead of the frame's centre (+a), the
// trailing one behind (−a).
fn wheelset_side(j: u32) -> real {
    return select(real(-1.0), real(1.0), j == 0u);
}

// `bogie_motion` of src/dynamics/bogie.rs: the suspension, the reactions on the frame and
// every body's accelerations, given each wheelset's contact forces and outputs.
fn bogie_motion(m: ModelLanes, b: BogieLanes, st_in: Vehicle, contacts_in: array<Contact, WHEELSETS>) -> VehicleDerivative {
    let r = m.raw;
    let zero = real(0.0);
    var st = st_in;
    var contacts = contacts_in;
    let yf = st.frame_q[0];
    let zf = st.frame_q[1];
    let phif = st.frame_q[2];
    let chif = st.frame_q[3];
    let psif = st.frame_q[4];
    let vyf = st.frame_v[0];
    let vzf = st.frame_v[1];
    let vphif = st.frame_v[2];
    let vchif = st.frame_v[3];
    let vpsif = st.frame_v[4];
    let kappa = r.curvature;
    let half = real(0.5);
    // Forces and moments on the frame: [Fy, Fz, Mx, My, Mz].
    var ff = array<real, 5>(zero, zero, zero, zero, zero);
    var d: Vehicle;
    var outs: array<Outputs, WHEELSETS>;
    for (var j = 0u; j < WHEELSETS; j++) {
        let w = st.w[j];
        let aj = wheelset_side(j) * b.a;
        var sums = contacts[j].sums;
        var out = contacts[j].out;
        // Box deflections summed over the two sides.
        let dx = w.q[0];
        let dvx = w.v[0];
        let dy = w.q[1] - yf - aj * psif + half * kappa * aj * aj;
        let dvy = w.v[1] - vyf - aj * vpsif;
        let dz = w.q[2] - zf + aj * chif;
        let dvz = w.v[2] - vzf + aj * vchif;
        let dphi = w.q[4] - phif;
        let dvphi = w.v[4] - vphif;
        let dpsi = w.q[3] + kappa * aj - psif;
        let dvpsi = w.v[3] - vpsif;
        let dm = damper_sums(m, w.d, array<real, 5>(dvx, dvy, dvz, dvphi, dvpsi));
        var c = dm.c;
        let fx = -(r.kx2 * dx + c[0]);
        let fy = -(r.ky2 * dy + c[1]);
        let fz = -(r.kz2 * dz + c[2]);
        let mx = -(r.arm2 * (r.kz2 * dphi + c[3]));
        let mz = -(r.arm2 * (r.kx2 * dpsi + c[4]));
        sums[0] += fx;
        sums[1] += fy;
        sums[2] += fz;
        sums[3] += mx;
        sums[4] += mz;
        var dw = wheelset_motion(m, w, sums, &out);
        dw.d = dm.dd;
        d.w[j] = dw;
        outs[j] = out;
        // Reactions on the frame: the forces at (a_j, ·, 0) and the box pairs' moments.
        ff[0] -= fy;
        ff[1] -= fz;
        ff[2] -= mx;
        ff[3] += aj * fz;
        ff[4] -= mz + aj * fy;
    }
    // Secondary suspension to the carbody on the track.
    ff[0] -= b.ky2s * yf + b.cy2s * vyf;
    ff[1] -= b.kz2s * zf + b.cz2s * vzf;
    ff[2] -= b.arm2s * (b.kz2s * phif + b.cz2s * vphif);
    ff[4] -= b.arm2s * b.kx2s * psif + b.yaw_damping * vpsif;
    let v = r.speed;
    d.frame_q = st.frame_v;
    d.frame_v[0] = ff[0] * b.inv_mass + r.gravity * r.sin_cant - kappa * v * v * r.cos_cant;
    d.frame_v[1] = ff[1] * b.inv_mass + r.gravity - r.gravity * r.cos_cant - kappa * v * v * r.sin_cant;
    d.frame_v[2] = ff[2] * b.inv_ixx;
    d.frame_v[3] = ff[3] * b.inv_iyy;
    d.frame_v[4] = ff[4] * b.inv_izz;
    return VehicleDerivative(d, outs);
}
