// Mirror of src/lane/mod.rs: the few lane operations whose IEEE behaviour the kernels
// rely on. `real` is f32 or f64 (an `alias` in the generated prelude, src/batch/gpu/shaders.rs).

// Lane::max / Lane::min: selects, so NaN handling matches the CPU lanes (WGSL's max/min
// leave NaN implementation-defined).
fn lmax(a: real, b: real) -> real {
    return select(b, a, a > b);
}

fn lmin(a: real, b: real) -> real {
    return select(b, a, a < b);
}

// Lane::is_finite through the f32 bit pattern (compilers may fold `x == x`). An f64 beyond
// the f32 range also reads as not finite: a state that large has blown up anyway.
fn is_finite(x: real) -> bool {
    return (bitcast<u32>(f32(x)) & 0x7f800000u) != 0x7f800000u;
}

// Lane::div_sqrt_f32: FASTSIM's Coulomb projection scale num/sqrt(den) in f32 for every
// precision, as on the CPU.
fn div_sqrt_f32(num: real, den: real) -> real {
    return real(f32(num) / sqrt(f32(den)));
}

// Lane::cbrt for the Hertz load scaling (x >= 1e-12, or NaN). WGSL has no f64 pow and no
// 64-bit integers for the CPU's bit-level estimate, so: an f32 estimate and two Newton
// steps in `real` (quadratic convergence from ~1e-7 reaches f64 rounding).
fn cbrt(x: real) -> real {
    var t = real(pow(f32(x), 1.0 / 3.0));
    t = t - (t * t * t - x) / (real(3.0) * t * t);
    t = t - (t * t * t - x) / (real(3.0) * t * t);
    return t;
}
