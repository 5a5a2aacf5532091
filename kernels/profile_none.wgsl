// The paper and conicity variants of the step module: no profile table is bound, and
// `profile_wheels` is never called (`GEOMETRY_PROFILE` is false; rhs.wgsl branches on it
// at compile time). Kept so that one rhs.wgsl serves every variant.

struct Wheels {
    sums: array<real, 5>,
    out: Outputs,
}

fn profile_wheels(m: ModelLanes, tr: TrackSample, st: State, u: real, du: real, lid: u32) -> Wheels {
    var w: Wheels;
    return w;
}
