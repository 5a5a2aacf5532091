//! The nonlinear critical speed (issue 10): the lowest speed at which a wheelset, displaced
//! laterally at t = 0 on ideal tangent track, keeps hunting instead of returning to the
//! centre.
//!
//! Method: every speed is one constant-speed lane of one lockstep batch, started from the
//! same lateral disturbance (`integration.initial_lateral`, on the rigid contact in the
//! profile geometry) and judged by the largest |y| over a window after a settling run: a
//! decaying motion is stable, one still above `threshold` (or a derailment) is hunting.
//! A coarse grid brackets the lowest hunting speed, then rounds of interior speeds narrow
//! the bracket to `tolerance`. GENSYS instead ramps one run's speed down from a hunting
//! state and reads the speed at which the limit cycle dies; both find the lowest speed
//! at which a large-amplitude limit cycle exists (the fold of the bifurcation diagram), the
//! ramp in one run, this method in lockstep lanes (our kernel's speed is a per-lane
//! constant). See docs/geometry.md.

use super::StudyError;
use crate::params::Params;
use crate::sim::{Candidate, Outcome, SimError, Status, TraceRow};
use std::sync::Arc;

/// What to search.
#[derive(Clone, Debug)]
pub struct CriticalSpec {
    pub scenario: String,
    /// (Cx, Cy, Cz) per axle box, N s/m (None: the parameter file's).
    pub dampers: Option<[f64; 3]>,
    /// Lateral displacement at t = 0, m.
    pub disturbance: f64,
    /// Coarse grid: from `v_min` to `v_max` every `step`, m/s.
    pub v_min: f64,
    pub v_max: f64,
    pub step: f64,
    /// Settling run before the judged window, and the window, m.
    pub settle: f64,
    pub window: f64,
    /// Largest |y| in the window that still counts as returned to the centre, m.
    pub threshold: f64,
    /// Width of the final bracket, m/s.
    pub tolerance: f64,
}

impl CriticalSpec {
    /// Defaults for `scenario`: 5 mm disturbance, 10–100 m/s every 2.5 m/s, 500 m to
    /// settle, 100 m judged, 0.5 mm threshold, 0.25 m/s bracket.
    pub fn new(scenario: &str) -> CriticalSpec {
        CriticalSpec {
            scenario: scenario.into(),
            dampers: None,
            disturbance: 0.005,
            v_min: 10.0,
            v_max: 100.0,
            step: 2.5,
            settle: 500.0,
            window: 100.0,
            threshold: 5e-4,
            tolerance: 0.25,
        }
    }
}

/// One evaluated speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedPoint {
    pub speed: f64,
    /// Largest |y| in the window (m; NaN for a failed lane).
    pub max_lateral: f64,
    pub flange_contact_fraction: f64,
    pub hunting: bool,
    /// `ok` or the failure (a derailment counts as hunting).
    pub status: String,
    /// The ramp method's blocks: half the peak-to-peak of y (the oscillation's amplitude
    /// about its own centre, m) and its frequency (Hz, from the first to the last upward
    /// crossing of that centre; None below two crossings). None for the grid method,
    /// whose lanes keep no trace.
    pub amplitude: Option<f64>,
    pub frequency_hz: Option<f64>,
}

/// Amplitude (half peak-to-peak, m) and frequency (Hz) of samples `y` at times `t`: the
/// frequency from the first to the last upward crossing of the centre (max + min)/2, with
/// a hysteresis of a fifth of the amplitude against noise, crossing times interpolated.
pub fn oscillation(t: &[f64], y: &[f64]) -> (f64, Option<f64>) {
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !(hi >= lo) {
        return (f64::NAN, None);
    }
    let amp = 0.5 * (hi - lo);
    let mid = 0.5 * (hi + lo);
    let h = 0.2 * amp;
    let mut armed = false;
    let (mut first, mut last, mut count) = (None, 0.0, 0usize);
    for k in 1..y.len() {
        if y[k] < mid - h {
            armed = true;
        }
        if armed && y[k - 1] <= mid && y[k] > mid {
            let tc = t[k - 1] + (t[k] - t[k - 1]) * (mid - y[k - 1]) / (y[k] - y[k - 1]);
            first.get_or_insert(tc);
            last = tc;
            count += 1;
            armed = false;
        }
    }
    let freq = match first {
        Some(t0) if count >= 2 && last > t0 => Some((count - 1) as f64 / (last - t0)),
        _ => None,
    };
    (amp, freq)
}

/// The search result.
#[derive(Clone, Debug, PartialEq)]
pub struct Critical {
    /// The lowest speed found hunting (None: stable over the whole grid, or already
    /// hunting at `v_min`: see `stable_below`).
    pub critical_speed: Option<f64>,
    /// The highest speed below it found stable.
    pub stable_below: Option<f64>,
    /// Every speed evaluated, sorted (the ramp method: the envelope of its slowest ramp).
    pub points: Vec<SpeedPoint>,
    /// The ramp method's readings: (deceleration m/s², speed read m/s) per ramp, fastest
    /// first; `critical_speed` is their extrapolation to a ramp of zero (empty for the grid).
    pub ramp_readings: Vec<(f64, Option<f64>)>,
}

impl Critical {
    /// The hunting frequency at the critical speed: that of the hunting point nearest above
    /// it that has one (the ramp method's blocks; None for the grid).
    pub fn frequency_at_critical(&self) -> Option<f64> {
        let v = self.critical_speed?;
        self.points
            .iter()
            .filter(|p| p.hunting && p.speed >= v - 1e-9)
            .min_by(|a, b| a.speed.total_cmp(&b.speed))
            .and_then(|p| p.frequency_hz)
    }
}

fn invalid(flag: &str, value: f64, allowed: &str) -> StudyError {
    StudyError::Invalid { flag: flag.into(), value: value.to_string(), allowed: allowed.into() }
}

/// Checks `spec` and returns the parameters of its runs: ideal track, no lateral
/// irregularity, run-in = settle, length = window, the disturbance at t = 0.
pub fn run_params(spec: &CriticalSpec, base: &Params) -> Result<Params, StudyError> {
    let pos =
        |flag: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(flag, v, "finite and > 0")) };
    pos("--v-min", spec.v_min)?;
    pos("--step", spec.step)?;
    pos("--window", spec.window)?;
    pos("--threshold", spec.threshold)?;
    pos("--tolerance", spec.tolerance)?;
    // Below this the bracket meets the spacing of the floats and cannot narrow further.
    if !(spec.tolerance >= 1e-6) {
        return Err(invalid("--tolerance", spec.tolerance, "at least 1e-6 m/s"));
    }
    if !(spec.v_max.is_finite() && spec.v_max > spec.v_min && spec.v_max <= 150.0) {
        return Err(invalid("--v-max", spec.v_max, "above --v-min and at most 150 m/s"));
    }
    if (spec.v_max - spec.v_min) / spec.step > 1000.0 {
        return Err(invalid("--step", spec.step, "at most 1000 grid speeds between --v-min and --v-max"));
    }
    // The ramp starts after --settle (`integration.ramp_start`, at most 1e6 m).
    if !(spec.settle.is_finite() && spec.settle >= 0.0 && spec.settle <= 1e6) {
        return Err(invalid("--settle", spec.settle, "0 <= value <= 1e6 m"));
    }
    if !(spec.disturbance.is_finite() && spec.disturbance.abs() <= 0.012 && spec.disturbance != 0.0) {
        return Err(invalid("--disturbance", spec.disturbance, "0 < |value| <= 0.012 m"));
    }
    let probe = crate::sim::setup::StabilityProbe {
        disturbance: spec.disturbance,
        settle: spec.settle,
        window: spec.window,
        threshold: spec.threshold,
    };
    let p = probe.params(base);
    // The probe's track is --settle then --window: a size limit met through them names
    // them, not the parameter they set.
    p.validate().map_err(|e| match size_limit(&e) {
        true => StudyError::Invalid {
            flag: "--window".into(),
            value: crate::params::fmt_num(spec.window),
            allowed: format!("a --settle + --window whose run the limits allow ({e})"),
        },
        false => SimError::from(e).into(),
    })?;
    p.scenario(&spec.scenario).map_err(|_| {
        let names: Vec<&str> = p.scenario.iter().map(|s| s.name.as_str()).collect();
        StudyError::Invalid { flag: "--scenario".into(), value: spec.scenario.clone(), allowed: names.join(", ") }
    })?;
    // The slowest run is the longest in steps: --settle + --window at --v-min.
    crate::params::limits::check_run(&p, spec.v_min).map_err(|e| StudyError::Invalid {
        flag: "--v-min".into(),
        value: crate::params::fmt_num(spec.v_min),
        allowed: format!(
            "a slowest speed whose run of --settle + --window ({} m) the limits allow: raise --v-min or shorten --settle or --window ({e})",
            crate::params::fmt_num(spec.settle + spec.window)
        ),
    })?;
    Ok(p)
}

/// Finds the critical speed of `spec` with `eval` (the command's evaluator).
pub fn critical_speed<E>(spec: &CriticalSpec, base: &Params, eval: &mut E) -> Result<Critical, StudyError>
where
    E: FnMut(&[Candidate]) -> Result<Vec<Outcome>, SimError>,
{
    let p = Arc::new(run_params(spec, base)?);
    let template = {
        let mut c = Candidate::new(p.clone(), &spec.scenario)?;
        if let Some(d) = spec.dampers {
            c.dampers = d;
        }
        c.validate()?;
        c
    };
    let mut points: Vec<SpeedPoint> = Vec::new();
    let mut run = |speeds: &[f64], points: &mut Vec<SpeedPoint>| -> Result<(), StudyError> {
        let cands: Vec<Candidate> = speeds.iter().map(|&v| Candidate { speed: v, ..template.clone() }).collect();
        for (c, o) in cands.iter().zip(eval(&cands)?) {
            let ok = o.status.is_ok();
            points.push(SpeedPoint {
                speed: c.speed,
                max_lateral: if ok { o.max_lateral_displacement } else { f64::NAN },
                flange_contact_fraction: o.flange_contact_fraction,
                hunting: !ok || o.max_lateral_displacement > spec.threshold,
                status: o.status.label(),
                amplitude: None,
                frequency_hz: None,
            });
        }
        points.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        Ok(())
    };
    let n = ((spec.v_max - spec.v_min) / spec.step + 1e-9).floor() as usize;
    let grid: Vec<f64> = (0..=n).map(|k| spec.v_min + k as f64 * spec.step).collect();
    run(&grid, &mut points)?;
    // The bracket: the lowest hunting speed and the speed just below it.
    let bracket = |points: &[SpeedPoint]| -> (Option<f64>, Option<f64>) {
        match points.iter().position(|q| q.hunting) {
            None => (None, points.last().map(|q| q.speed)),
            Some(0) => (Some(points[0].speed), None),
            Some(k) => (Some(points[k].speed), Some(points[k - 1].speed)),
        }
    };
    loop {
        let (hunt, stable) = bracket(&points);
        let (Some(hi), Some(lo)) = (hunt, stable) else { break };
        // (A bracket the floats cannot split any more ends the search too.)
        if hi - lo <= spec.tolerance || lo + (hi - lo) / 8.0 <= lo {
            break;
        }
        // Seven interior speeds: the bracket shrinks eightfold per round.
        let inner: Vec<f64> = (1..8).map(|k| lo + (hi - lo) * k as f64 / 8.0).collect();
        run(&inner, &mut points)?;
    }
    let (critical_speed, stable_below) = bracket(&points);
    Ok(Critical { critical_speed, stable_below, points, ramp_readings: Vec::new() })
}

/// The ramp method's settings on top of a [`CriticalSpec`] (whose `v_max` is the start,
/// `v_min` the end, `settle` the run at `v_max` before the ramp, `disturbance` and
/// `threshold` as in the grid method).
#[derive(Clone, Copy, Debug)]
pub struct RampSpec {
    /// Deceleration of the fastest of the three ramps, m/s² (> 0); the others run at a
    /// half and a quarter of it.
    pub deceleration: f64,
    /// Track length of one envelope block (the largest |y| per block), m.
    pub envelope: f64,
}

impl RampSpec {
    /// The three ramps of [`critical_speed_ramp`]: this deceleration, a half and a quarter.
    pub fn rates(&self) -> [RampSpec; 3] {
        [1.0, 0.5, 0.25].map(|f| RampSpec { deceleration: f * self.deceleration, ..*self })
    }
}

impl Default for RampSpec {
    /// 0.5 m/s² and 50 m blocks: at 30 m/s a block spans 0.8 m/s of speed.
    fn default() -> Self {
        RampSpec { deceleration: 0.5, envelope: 50.0 }
    }
}

/// The parameters and candidate of the ramp run: ideal track, the disturbance at t = 0,
/// `settle` m at `v_max`, then V falls at `deceleration` down to `v_min`.
pub fn ramp_candidate(spec: &CriticalSpec, ramp: &RampSpec, base: &Params) -> Result<Candidate, StudyError> {
    let mut p = run_params(spec, base)?;
    if !(ramp.deceleration.is_finite() && ramp.deceleration > 0.0 && ramp.deceleration <= 10.0) {
        return Err(invalid("--ramp", ramp.deceleration, "0 < value <= 10 m/s^2"));
    }
    if !(ramp.envelope.is_finite() && ramp.envelope > 0.0) {
        return Err(invalid("--envelope", ramp.envelope, "finite and > 0 m"));
    }
    if spec.v_min < 2.0 {
        return Err(invalid("--v-min", spec.v_min, "at least 2 m/s with --method ramp"));
    }
    let t_ramp = (spec.v_max - spec.v_min) / ramp.deceleration;
    p.track.run_in = 0.0;
    p.track.length = spec.settle + spec.v_max * t_ramp;
    p.integration.speed_ramp = -ramp.deceleration;
    p.integration.ramp_start = spec.settle;
    let mut c = Candidate::new(Arc::new(p), &spec.scenario)?;
    c.speed = spec.v_max;
    if let Some(d) = spec.dampers {
        c.dampers = d;
    }
    // The run is counted at v_max, so a slow ramp meets the run limits (steps, track table
    // nodes, safety samples) through the track length: say which setting makes the run
    // that long. Any other bad value (a damper) is named as it is.
    c.params.validate().map_err(SimError::from).and_then(|_| c.validate()).map_err(|e| match e {
        SimError::Param(e) if size_limit(&e) => StudyError::Invalid {
            flag: "--ramp".into(),
            value: ramp.deceleration.to_string(),
            allowed: format!(
                "a ramp (of the three: --ramp, a half and a quarter of it) whose run the limits allow: \
                 {} -> {} m/s at this rate is {t_ramp:.0} s, {:.0} m of track at --v-max; raise --ramp or \
                 --v-min, or lower --v-max ({e})",
                spec.v_max,
                spec.v_min,
                spec.settle + spec.v_max * t_ramp
            ),
        },
        e => e.into(),
    })?;
    Ok(c)
}

/// Whether `e` is a run-size limit (`params::limits`: steps, table nodes, safety samples,
/// memory) rather than a bad value of a field.
fn size_limit(e: &crate::params::ParamError) -> bool {
    match e {
        crate::params::ParamError::Invalid { field, .. } => matches!(
            field.as_str(),
            "steps per run"
                | "track.table_spacing"
                | "track.lateral_spacing"
                | "track.length / safety.sample_spacing"
                | "safety.mean_length"
                | "batch memory"
        ),
        _ => false,
    }
}

/// The nonlinear critical speed by GENSYS's method: a run from a disturbed state at
/// `v_max`, held for `settle` m so that the limit cycle forms, then the speed ramps down.
/// One ramp reads the speed at the last instant |y| exceeds `threshold`. That reading lags
/// the speed at which the cycle dies, because the motion needs time to decay once the
/// speed is below it: near a Hopf point the decay rate grows linearly from zero, so the lag
/// grows as √a (a: the deceleration); past a fold it is ∝ a. Either way the readings of
/// ramps a, a/2, a/4 converge geometrically, and Aitken's Δ² extrapolation of the three
/// gives the speed for a ramp of zero (`critical_speed`; if the readings do not converge
/// monotonically, the slowest ramp's reading; if a ramp still hunts at its end, that
/// ramp's reading with `stable_below` None: lower `v_min`). `points` are the slowest ramp's envelope
/// (the largest |y| per `ramp.envelope` m block, against the block's mean speed), and
/// `stable_below` the mean speed of its first block after the reading.
///
/// `trace(candidate, sink)` runs one candidate and feeds its trace rows to `sink` (the
/// command's `Evaluator::trace`).
pub fn critical_speed_ramp<T>(
    spec: &CriticalSpec,
    ramp: &RampSpec,
    base: &Params,
    trace: &mut T,
) -> Result<Critical, StudyError>
where
    T: FnMut(&Candidate, &mut dyn FnMut(&TraceRow)) -> Result<Outcome, SimError>,
{
    let rates = ramp.rates();
    let mut runs = Vec::with_capacity(3);
    for r in &rates {
        runs.push(one_ramp(spec, r, base, trace)?);
    }
    let readings: Vec<(f64, Option<f64>)> =
        rates.iter().zip(&runs).map(|(a, r)| (a.deceleration, r.critical_speed)).collect();
    // A ramp that still hunts at its end (or failed) read only the end of the ramp, not
    // where the hunting dies: then the result is that (stable_below None: lower v_min).
    if let Some(k) = runs.iter().position(|r| r.critical_speed.is_some() && r.stable_below.is_none()) {
        let mut r = runs.swap_remove(k);
        r.ramp_readings = readings;
        return Ok(r);
    }
    let mut last = runs.pop().expect("three runs");
    last.critical_speed = match [readings[0].1, readings[1].1, readings[2].1] {
        [Some(v0), Some(v1), Some(v2)] => Some(aitken(v0, v1, v2)),
        [.., v2] => v2,
    };
    last.ramp_readings = readings;
    Ok(last)
}

/// Aitken's Δ² limit of v0, v1, v2 when their steps keep one sign and shrink (geometric
/// convergence); otherwise v2.
pub fn aitken(v0: f64, v1: f64, v2: f64) -> f64 {
    let (d1, d2) = (v1 - v0, v2 - v1);
    if d1 * d2 > 0.0 && d2.abs() < d1.abs() {
        v2 + d2 * d2 / (d1 - d2)
    } else {
        v2
    }
}

/// One ramp of [`critical_speed_ramp`]: its reading in `critical_speed`.
fn one_ramp<T>(spec: &CriticalSpec, ramp: &RampSpec, base: &Params, trace: &mut T) -> Result<Critical, StudyError>
where
    T: FnMut(&Candidate, &mut dyn FnMut(&TraceRow)) -> Result<Outcome, SimError>,
{
    let c = ramp_candidate(spec, ramp, base)?;
    let t_r = spec.settle / spec.v_max;
    let speed_at = |t: f64| spec.v_max - ramp.deceleration * (t - t_r).max(0.0);
    // Per envelope block: speed sum, max |y|, rows, first t, and the block's (t, y).
    struct Block {
        speed_sum: f64,
        max_y: f64,
        rows: usize,
        t0: f64,
        t: Vec<f64>,
        y: Vec<f64>,
    }
    let mut blocks: Vec<Block> = Vec::new();
    let mut last_exceed: Option<f64> = None;
    let mut block_start_s = 0.0;
    let mut sink = |row: &TraceRow| {
        if row.t < t_r {
            return;
        }
        let y_signed = row.state.q[crate::dynamics::Y];
        let y = y_signed.abs();
        if y > spec.threshold || !y.is_finite() {
            last_exceed = Some(row.t);
        }
        if blocks.is_empty() || row.s - block_start_s >= ramp.envelope {
            blocks.push(Block { speed_sum: 0.0, max_y: 0.0, rows: 0, t0: row.t, t: Vec::new(), y: Vec::new() });
            block_start_s = row.s;
        }
        let b = blocks.last_mut().expect("pushed above");
        b.speed_sum += speed_at(row.t);
        b.max_y = b.max_y.max(y);
        b.rows += 1;
        b.t.push(row.t);
        b.y.push(y_signed);
    };
    let o = trace(&c, &mut sink)?;
    let status = o.status.label();
    let mut points: Vec<SpeedPoint> = blocks
        .iter()
        .map(|b| {
            let (amp, freq) = oscillation(&b.t, &b.y);
            SpeedPoint {
                speed: b.speed_sum / b.rows as f64,
                max_lateral: b.max_y,
                flange_contact_fraction: f64::NAN,
                hunting: b.max_y > spec.threshold,
                status: "ok".into(),
                amplitude: Some(amp),
                frequency_hz: freq,
            }
        })
        .collect();
    if !o.status.is_ok() {
        // The run failed (a derailment or Nadal's limit): hunting down to that speed. A
        // failure before the ramp began says only that the critical speed lies below
        // --v-max: no reading (it used to read --v-max itself).
        if let Status::Failed { time, reason } = &o.status {
            if *time <= t_r {
                return Err(StudyError::Invalid {
                    flag: "--v-max".into(),
                    value: spec.v_max.to_string(),
                    allowed: format!(
                        "a starting speed the disturbed run survives: at {} m/s it failed after {time:.2} s, before the ramp began ({reason}); the critical speed lies below it: lower --v-max or use --method grid",
                        spec.v_max
                    ),
                });
            }
            last_exceed = Some(*time);
        }
        if let Some(p) = points.last_mut() {
            p.hunting = true;
            p.status = status;
        }
    }
    let critical_speed = last_exceed.map(speed_at);
    // The first block wholly after the last exceedance (none: hunting to the end, or failed).
    let stable_below = match (last_exceed, o.status.is_ok()) {
        (_, false) => None,
        (None, true) => points.first().map(|p| p.speed),
        (Some(t), true) => blocks.iter().position(|b| b.t0 > t).map(|k| points[k].speed),
    };
    points.reverse();
    Ok(Critical { critical_speed, stable_below, points, ramp_readings: Vec::new() })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled sine (plus an offset and a little noise below the hysteresis) gives back
    /// its amplitude and frequency; a constant and a single swing give no frequency.
    #[test]
    fn oscillation_reads_amplitude_and_frequency() {
        let t: Vec<f64> = (0..2000).map(|k| k as f64 * 2e-3).collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, &t)| 1e-3 + 3e-4 * (2.0 * std::f64::consts::PI * 2.7 * t).sin() + 1e-6 * ((k % 7) as f64 - 3.0))
            .collect();
        let (a, f) = oscillation(&t, &y);
        assert!((a - 3e-4).abs() < 4e-6, "{a}");
        assert!((f.unwrap() - 2.7).abs() < 2e-3, "{f:?}");
        assert_eq!(oscillation(&t, &vec![1.0; 2000]).1, None);
        let half: Vec<f64> = t.iter().map(|&t| (std::f64::consts::PI * t / 4.0).sin()).collect();
        assert_eq!(oscillation(&t, &half).1, None);
    }

    /// Aitken's Δ² is exact on a geometric sequence (lag ∝ a^p, ramps halving: steps
    /// shrink by 2^-p), and falls back to the last value when the steps do not shrink.
    #[test]
    fn aitken_is_exact_on_geometric_lags() {
        for p in [0.5, 0.63, 1.0] {
            let v = |a: f64| 40.0 - 7.0 * a.powf(p);
            let got = aitken(v(0.5), v(0.25), v(0.125));
            assert!((got - 40.0).abs() < 1e-9, "p = {p}: {got}");
        }
        assert_eq!(aitken(30.0, 33.0, 37.0), 37.0);
        assert_eq!(aitken(30.0, 33.0, 32.0), 32.0);
    }

    /// A synthetic evaluator that hunts above 47.3 m/s: the search brackets it to the
    /// tolerance, and every grid speed is evaluated once.
    #[test]
    fn bracket_narrows_to_the_tolerance() {
        let p = Params::defaults();
        let spec = CriticalSpec::new("P1");
        let mut calls = 0;
        let mut eval = |c: &[Candidate]| -> Result<Vec<Outcome>, SimError> {
            calls += 1;
            Ok(c.iter()
                .map(|c| Outcome {
                    wear: 1.0,
                    wear_flange: 0.0,
                    comfort: 1.0,
                    safety: 1.0,
                    safety_limit: 1.0,
                    status: Status::Ok,
                    max_lateral_displacement: if c.speed > 47.3 { 4e-3 } else { 1e-6 },
                    flange_contact_fraction: 0.0,
                    peak_flange_force: 0.0,
                    instability_rms: 0.0,
                    max_y_over_q: 0.0,
                    nadal_limit: None,
                    steps: 1,
                    bogie: None,
                })
                .collect())
        };
        let r = critical_speed(&spec, &p, &mut eval).unwrap();
        let (v, s) = (r.critical_speed.unwrap(), r.stable_below.unwrap());
        assert!(v > 47.3 && s <= 47.3 && v - s <= spec.tolerance, "{s} .. {v}");
        assert_eq!(calls, 3, "grid, then two rounds of 8x narrowing (2.5 → 0.31 → 0.04 m/s)");
        assert_eq!(r.points.len(), 37 + 14);
    }

    #[test]
    fn bad_settings_name_the_flag() {
        let p = Params::defaults();
        let e = run_params(&CriticalSpec { v_max: 5.0, ..CriticalSpec::new("P1") }, &p).unwrap_err().to_string();
        assert!(e.contains("--v-max"), "{e}");
        let e = run_params(&CriticalSpec { disturbance: 0.02, ..CriticalSpec::new("P1") }, &p).unwrap_err().to_string();
        assert!(e.contains("--disturbance"), "{e}");
        let e = run_params(&CriticalSpec::new("P9"), &p).unwrap_err().to_string();
        assert!(e.contains("--scenario P9"), "{e}");
    }
}
