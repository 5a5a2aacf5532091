// Mapping "lane": one invocation per candidate, WORKGROUP_SIZE candidates per workgroup.
// Both wheels' FASTSIM problems are solved in turn by the invocation itself.

fn lane_index(wid: vec3<u32>, lid: u32) -> u32 {
    return wid.x * WORKGROUP_SIZE + lid;
}

// Each invocation owns its lane's words.
fn is_writer(lid: u32) -> bool {
    return true;
}

fn creep_forces(p0: TangentialProblem, p1: TangentialProblem, lid: u32) -> array<CreepForces, 2> {
    return array<CreepForces, 2>(fastsim(p0), fastsim(p1));
}
