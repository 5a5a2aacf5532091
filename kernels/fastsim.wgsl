// Mirror of src/contact/fastsim.rs: Kalker's FASTSIM, strip-discretised, one problem per
// invocation. The normalised grid (GRID_* arrays, NX, NY) is generated into the prelude
// from `Grid` on the host, in f64 and rounded once to `real`, exactly as `L::splat` does.
// The CPU marches STRIPS_AT_ONCE strips side by side; that grouping does not change the
// order of any sum (each strip sums its own cells, strips are added in order j), so here
// the strips simply run one after the other (`fastsim`), or side by side on the threads
// of a workgroup (`creep_strips.wgsl`), with the same sums in the same order.

struct TangentialProblem {
    a: real,
    b: real,
    normal: real,
    xi: real,
    eta: real,
    spin: real,
    mu: real,
    l1: real,
    l2: real,
    l3: real,
}

struct CreepForces {
    fx: real,
    fy: real,
    mz: real,
}

// Per-problem quantities shared by all strips (`Common` on the CPU).
struct FastsimCommon {
    dy: real,
    bound_scale: real,
    xi_l1: real,
    eta_l2: real,
    phi_l3: real,
}

fn fastsim_common(p: TangentialProblem) -> FastsimCommon {
    return FastsimCommon(
        p.b * GRID_DY_FRAC,
        // Traction bound μ p_n = μ · peak · N/(ab) · shape.
        p.mu * GRID_PEAK * p.normal / (p.a * p.b),
        p.xi / p.l1,
        p.eta / p.l2,
        p.spin / p.l3,
    );
}

// The forces of strip j (`strips` on the CPU, one strip): its cells summed in order k.
fn fastsim_strip(p: TangentialProblem, c: FastsimCommon, j: u32) -> CreepForces {
    let y = p.b * GRID_YHAT[j];
    let aj = p.a * GRID_SHAT[j];
    let area = aj * GRID_AREA_FRAC * c.dy;
    // The x-creepage term is constant along a strip.
    let cx = c.xi_l1 - c.phi_l3 * y;
    var px = real(0.0);
    var py = real(0.0);
    var f = CreepForces(real(0.0), real(0.0), real(0.0));
    for (var k = 0u; k < NX; k++) {
        // Marched interval: leading edge -> first centre (half step), then centre to centre.
        let h = aj * GRID_H_FRAC[k];
        let xm = aj * GRID_XM_FRAC[k];
        let xc = aj * GRID_XC_FRAC[k];
        px -= cx * h;
        py -= (c.eta_l2 + c.phi_l3 * xm) * h;
        let bound = c.bound_scale * GRID_SHAPE[j * NX + k];
        // Saturation test on squares; the scale μ p_n/|p| in f32 (`div_sqrt_f32`).
        let q = px * px + py * py;
        let sat = q > bound * bound;
        let scale = select(real(1.0), div_sqrt_f32(bound, q), sat);
        px *= scale;
        py *= scale;
        f.fx += px * area;
        f.fy += py * area;
        f.mz += (xc * py - y * px) * area;
    }
    return f;
}

// FASTSIM of one problem: strips added in order j.
fn fastsim(p: TangentialProblem) -> CreepForces {
    let c = fastsim_common(p);
    var f = CreepForces(real(0.0), real(0.0), real(0.0));
    for (var j = 0u; j < NY; j++) {
        let s = fastsim_strip(p, c, j);
        f.fx += s.fx;
        f.fy += s.fy;
        f.mz += s.mz;
    }
    return f;
}

// Frictional power density proxy T_γ = |Fx ξ + Fy η + Mz φ|, N (the paper's wear number).
fn wear_number(f: CreepForces, xi: real, eta: real, spin: real) -> real {
    return abs(f.fx * xi + f.fy * eta + f.mz * spin);
}
