// Mirror of `hermite_sample` in src/layout/tables.rs (= `HermiteTable::eval`) over the flat
// tables: table d has
// (offset, len) at tables[2d], tables[2d + 1] and (s0, h) at consts[C_TABLES + 2d], +1;
// node k stores the value at nodes[2 (offset + k)] and the slope at nodes[2 (offset + k) + 1].
// Realisation r owns tables 3r (left rail z), 3r + 1 (right rail z), 3r + 2 (alignment y).

struct HermiteValue {
    v: real,
    dv: real,
}

fn hermite_sample(d: u32, s: real) -> HermiteValue {
    let offset = tables[2u * d];
    let len = tables[2u * d + 1u];
    let s0 = consts[C_TABLES + 2u * d];
    let h = consts[C_TABLES + 2u * d + 1u];
    let last = real(len - 1u);
    let t = (s - s0) / h;
    let inside = select(real(0.0), real(1.0), (t >= real(0.0)) & (t <= last));
    let tc = lmin(lmax(t, real(0.0)), last);
    // Segment [i, i+1] with i <= len-2, so that tc = last lies at u = 1 of the last segment.
    let fi = lmin(floor(tc), last - real(1.0));
    let k = offset + u32(fi);
    let u = tc - fi;

    let p0 = nodes[2u * k];
    let p1 = nodes[2u * k + 2u];
    let m0 = nodes[2u * k + 1u] * h;
    let m1 = nodes[2u * k + 3u] * h;

    let u2 = u * u;
    let u3 = u2 * u;
    let h00 = real(2.0) * u3 - real(3.0) * u2 + real(1.0);
    let h10 = u3 - real(2.0) * u2 + u;
    let h01 = real(3.0) * u2 - real(2.0) * u3;
    let h11 = u3 - u2;
    let value = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;

    let d00 = real(6.0) * u2 - real(6.0) * u;
    let d10 = real(3.0) * u2 - real(4.0) * u + real(1.0);
    let d01 = real(6.0) * u - real(6.0) * u2;
    let d11 = real(3.0) * u2 - real(2.0) * u;
    let slope = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h;

    // 0 for finite s, NaN otherwise.
    let poison = s - s;
    return HermiteValue(value + poison, slope * inside + poison);
}

// Mirror of `track_distance` in src/sim/run.rs: V0 t + a max(0, t − t_r)² / 2.
fn track_distance(speed: real, ramp: real, ramp_start: real, t: real) -> real {
    let tau = lmax(t - ramp_start, real(0.0));
    return speed * t + real(0.5) * ramp * tau * tau;
}

// Mirror of `sample_track` in src/sim/run.rs: the track under one wheelset of a lane at
// time t, s = track_distance(t) + x − `behind` (0 for the leading wheelset, the wheelbase
// 2a for the bogie's trailing one), from realisation `r`.
fn sample_track(r: u32, speed: real, ramp: real, ramp_start: real, t: real, x: real, behind: real) -> TrackSample {
    let s = track_distance(speed, ramp, ramp_start, t) + x - behind;
    let zl = hermite_sample(TABLES_PER_TRACK * r, s);
    let zr = hermite_sample(TABLES_PER_TRACK * r + 1u, s);
    let y = hermite_sample(TABLES_PER_TRACK * r + 2u, s);
    return TrackSample(array<real, 2>(zl.v, zr.v), array<real, 2>(zl.dv, zr.dv), y.v, y.dv);
}
