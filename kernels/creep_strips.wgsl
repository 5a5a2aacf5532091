// Mapping "strips": one workgroup of WORKGROUP_SIZE invocations per candidate. Every
// invocation runs the candidate's (cheap) per-lane arithmetic redundantly, with identical
// values; only FASTSIM is split: the 2 NY strips of both wheels are spread over the
// invocations, and after a barrier each invocation adds the strip forces in strip order,
// so the sums (and the results) are those of the one-invocation mapping.

var<workgroup> strip_forces: array<CreepForces, STRIP_UNITS>;

fn lane_index(wid: vec3<u32>, lid: u32) -> u32 {
    return wid.x;
}

// Invocation 0 writes the candidate's results (the others hold the same values).
fn is_writer(lid: u32) -> bool {
    return lid == 0u;
}

fn creep_forces(p0: TangentialProblem, p1: TangentialProblem, lid: u32) -> array<CreepForces, 2> {
    let c0 = fastsim_common(p0);
    let c1 = fastsim_common(p1);
    for (var u = lid; u < STRIP_UNITS; u += WORKGROUP_SIZE) {
        if u < NY {
            strip_forces[u] = fastsim_strip(p0, c0, u);
        } else {
            strip_forces[u] = fastsim_strip(p1, c1, u - NY);
        }
    }
    workgroupBarrier();
    var f: array<CreepForces, 2>;
    for (var j = 0u; j < NY; j++) {
        let a = strip_forces[j];
        f[0].fx += a.fx;
        f[0].fy += a.fy;
        f[0].mz += a.mz;
        let b = strip_forces[NY + j];
        f[1].fx += b.fx;
        f[1].fy += b.fy;
        f[1].mz += b.mz;
    }
    // strip_forces is rewritten by the next call.
    workgroupBarrier();
    return array<CreepForces, 2>(fastsim_scale(f[0], c0), fastsim_scale(f[1], c1));
}
