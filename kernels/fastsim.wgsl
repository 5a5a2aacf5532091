// Mirror of src/contact/fastsim.rs: Kalker's FASTSIM, strip-discretised, on tractions
// normalised by the bound scale τ = μ · peak · N/(ab), one problem per invocation. The
// normalised grid (GRID_* arrays, NX, NY) and the guards (FASTSIM_CREEP_GUARD for this
// precision, FASTSIM_INCREMENT_GUARD, FASTSIM_TAU_FLOOR) are generated into the prelude from
// `Grid` and the Rust constants on the host, in f64 and rounded once to `real`, exactly as
// `L::splat` does. The CPU marches STRIPS_AT_ONCE strips side by side; that grouping does
// not change the order of any sum (each strip sums its own cells, strips are added in order
// j), so here the strips simply run one after the other (`fastsim`), or side by side on the
// threads of a workgroup (`creep_strips.wgsl`), with the same sums in the same order.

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
    // Bound scale τ, Pa: the bound of a cell is τ · shape.
    tau: real,
    // Normalised creepage rates ξ/(L1 τ'), η/(L2 τ'), φ/(L3 τ').
    kx: real,
    ky: real,
    kphi: real,
}

// `Common::new`: the bound scale and the normalised rates, with the two guards as selects
// (a lane within them is multiplied by exactly 1).
fn fastsim_common(p: TangentialProblem) -> FastsimCommon {
    let one = real(1.0);
    let tau = p.mu * GRID_PEAK * p.normal / (p.a * p.b);
    let norm = lmax(tau, FASTSIM_TAU_FLOOR);
    let m0 = lmax(lmax(abs(p.xi), abs(p.eta)), abs(p.spin));
    let guard = FASTSIM_CREEP_GUARD;
    let s1 = select(one, guard / m0, m0 > guard);
    var kx = p.xi * s1 / (p.l1 * norm);
    var ky = p.eta * s1 / (p.l2 * norm);
    var kphi = p.spin * s1 / (p.l3 * norm);
    let r = (abs(kx) + abs(ky) + abs(kphi) * (p.a + p.b)) * (p.a + p.a);
    let limit = FASTSIM_INCREMENT_GUARD;
    let s2 = select(one, limit / r, r > limit);
    kx *= s2;
    ky *= s2;
    kphi *= s2;
    return FastsimCommon(p.b * GRID_DY_FRAC, tau, kx, ky, kphi);
}

// Per-strip running state of the march (`Strip` on the CPU): normalised traction and the
// sums Σ P_x, Σ P_y, Σ x̂_c P_y.
struct Strip {
    px: real,
    py: real,
    sx: real,
    sy: real,
    sxy: real,
}

// `Strip::element`: add the increment, saturate (test on squares against shape²), sum.
fn strip_element(s: ptr<function, Strip>, ix: real, iy: real, cell: u32, xc_frac: real) {
    (*s).px -= ix;
    (*s).py -= iy;
    let q = (*s).px * (*s).px + (*s).py * (*s).py;
    let sat = q > GRID_SHAPE_SQ[cell];
    let scale = select(real(1.0), GRID_SHAPE[cell] * rsqrt(q), sat);
    (*s).px *= scale;
    (*s).py *= scale;
    (*s).sx += (*s).px;
    (*s).sy += (*s).py;
    (*s).sxy += (*s).py * xc_frac;
}

// The normalised forces of strip j (`strips` on the CPU with one strip), before τ.
fn fastsim_strip(p: TangentialProblem, c: FastsimCommon, j: u32) -> CreepForces {
    let half = real(0.5);
    let y = p.b * GRID_YHAT[j];
    let aj = p.a * GRID_SHAT[j];
    // Centre-to-centre step h = 2a_j/nx; the first element is reached by half a step.
    let hf = aj * GRID_STEP_FRAC;
    let ix = (c.kx - c.kphi * y) * hf;
    let ay = c.ky * hf;
    let by = c.kphi * aj * hf;
    var s = Strip(real(0.0), real(0.0), real(0.0), real(0.0), real(0.0));
    let iy0 = (ay + by * GRID_XM_FRAC[0]) * half;
    strip_element(&s, ix * half, iy0, j * NX, GRID_XC_FRAC[0]);
    for (var k = 1u; k < NX; k++) {
        let iy = ay + by * GRID_XM_FRAC[k];
        strip_element(&s, ix, iy, j * NX + k, GRID_XC_FRAC[k]);
    }
    // Element area 2a_j/nx · Δy; Mz = Σ (x_c P_y − y P_x) ΔA with x_c = a_j x̂_c.
    let area = hf * c.dy;
    return CreepForces(s.sx * area, s.sy * area, (aj * s.sxy - y * s.sx) * area);
}

// Back from normalised tractions to newtons.
fn fastsim_scale(f: CreepForces, c: FastsimCommon) -> CreepForces {
    return CreepForces(f.fx * c.tau, f.fy * c.tau, f.mz * c.tau);
}

// FASTSIM of one problem: strips added in order j, then scaled by τ.
fn fastsim(p: TangentialProblem) -> CreepForces {
    let c = fastsim_common(p);
    var f = CreepForces(real(0.0), real(0.0), real(0.0));
    for (var j = 0u; j < NY; j++) {
        let s = fastsim_strip(p, c, j);
        f.fx += s.fx;
        f.fy += s.fy;
        f.mz += s.mz;
    }
    return fastsim_scale(f, c);
}

// Frictional power density proxy T_γ = |Fx ξ + Fy η + Mz φ|, N (the paper's wear number).
fn wear_number(f: CreepForces, xi: real, eta: real, spin: real) -> real {
    return abs(f.fx * xi + f.fy * eta + f.mz * spin);
}
