//! Full-factorial maps: every combination of scenario, vertical irregularity level,
//! lateral alignment amplitude, seed, speed and the three dampers.
//!
//! Point order (documented, deterministic): row-major over the factors in the order of
//! [`FACTORS`], the last (`cz`) varying fastest. Point j has digits
//! j = ((((((i_sc·n_irr + i_irr)·n_lat + i_lat)·n_seed + i_seed)·n_v + i_v)·n_cx + i_cx)·n_cy + i_cy)·n_cz + i_cz.

use super::record::{Header, Row};
use super::shard::Shard;
use super::{stream, StudyError};

use crate::params::{Params, VerticalLevel};
use crate::sim::{Candidate, Outcome, SimError};
use serde_json::json;
use std::sync::Arc;

/// The factors in point order (slowest first), named as `batch` names its columns.
pub const FACTORS: [&str; 8] =
    ["scenario", "track.vertical", "track.lateral_amplitude", "seed", "speed", "cx", "cy", "cz"];

/// The input columns of a map row (the `batch` input columns, in `batch`'s order).
pub const COLUMNS: [&str; 8] =
    ["scenario", "cx", "cy", "cz", "speed", "seed", "track.vertical", "track.lateral_amplitude"];

/// Largest number of points of one map.
pub const MAX_POINTS: u64 = 1 << 40;

/// The values of every factor.
#[derive(Clone, Debug, PartialEq)]
pub struct MapSpec {
    pub scenario: Vec<String>,
    /// Vertical levels as written: ideal, low, high, paper or A in rad·m.
    pub irregularity: Vec<String>,
    /// Lateral alignment amplitudes A_y, m.
    pub lateral_amplitude: Vec<f64>,
    pub seed: Vec<u64>,
    /// Speeds, m/s.
    pub speed: Vec<f64>,
    /// Dampers per axle box, N s/m.
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    pub cz: Vec<f64>,
}

impl MapSpec {
    /// Paper Figure 2: P1 tangent track, Cx = Cz = 1e5 N s/m, Cy = d1..d4 = 0, 1e3, 1e4,
    /// 1e5 N s/m (Table 2), V = 20..60 m/s, ideal, low and high vertical irregularity, no
    /// lateral irregularity, the parameter file's seed.
    pub fn figure2(base: &Params) -> MapSpec {
        MapSpec {
            scenario: vec!["P1".into()],
            irregularity: vec!["ideal".into(), "low".into(), "high".into()],
            lateral_amplitude: vec![0.0],
            seed: vec![base.track.seed],
            speed: vec![20.0, 30.0, 40.0, 50.0, 60.0],
            cx: vec![1e5],
            cy: vec![0.0, 1e3, 1e4, 1e5],
            cz: vec![1e5],
        }
    }

    /// The factors recorded in a map's study header (for charts drawn by `merge`).
    pub fn from_header(h: &Header) -> Option<MapSpec> {
        if h.kind != "map" {
            return None;
        }
        let sp = &h.spec;
        let f = |k: &str| -> Option<Vec<f64>> { sp.get(k)?.as_array()?.iter().map(|v| v.as_f64()).collect() };
        let w = |k: &str| -> Option<Vec<String>> {
            sp.get(k)?.as_array()?.iter().map(|v| v.as_str().map(String::from)).collect()
        };
        Some(MapSpec {
            scenario: w("scenario")?,
            irregularity: w("track.vertical")?,
            lateral_amplitude: f("track.lateral_amplitude")?,
            seed: sp.get("seed")?.as_array()?.iter().map(|v| v.as_u64()).collect::<Option<Vec<u64>>>()?,
            speed: f("speed")?,
            cx: f("cx")?,
            cy: f("cy")?,
            cz: f("cz")?,
        })
    }

    /// Number of values of each factor, in [`FACTORS`] order.
    pub fn sizes(&self) -> [usize; 8] {
        [
            self.scenario.len(),
            self.irregularity.len(),
            self.lateral_amplitude.len(),
            self.seed.len(),
            self.speed.len(),
            self.cx.len(),
            self.cy.len(),
            self.cz.len(),
        ]
    }

    /// Number of points (None past [`MAX_POINTS`]).
    pub fn len(&self) -> Option<u64> {
        self.sizes().iter().try_fold(1u64, |a, &n| a.checked_mul(n as u64).filter(|&p| p <= MAX_POINTS))
    }

    pub fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// The factor indices of point j, in [`FACTORS`] order.
    pub fn digits(&self, mut j: u64) -> [usize; 8] {
        let sizes = self.sizes();
        let mut d = [0usize; 8];
        for k in (0..8).rev() {
            let n = sizes[k] as u64;
            d[k] = (j % n) as usize;
            j /= n;
        }
        d
    }

    /// Factors with more than one value, in point order.
    pub fn varying(&self) -> Vec<usize> {
        self.sizes().iter().enumerate().filter(|(_, &n)| n > 1).map(|(k, _)| k).collect()
    }

    pub fn factor_value(&self, k: usize, i: usize) -> f64 {
        match k {
            5 => self.cx[i],
            6 => self.cy[i],
            7 => self.cz[i],
            4 => self.speed[i],
            _ => f64::NAN,
        }
    }

    /// Point index of the factor digits `d` (the inverse of [`MapSpec::digits`]).
    pub fn index_of(&self, d: &[usize; 8]) -> u64 {
        self.sizes().iter().zip(d).fold(0u64, |j, (&n, &i)| j * n as u64 + i as u64)
    }

    /// The input fields of point j in `batch`'s column order (scenario, cx, cy, cz, speed,
    /// seed, then the vertical irregularity and the lateral amplitude), without the seed
    /// for a comparison's group (`MapComparison`).
    pub fn input_text(&self, j: u64, with_seed: bool) -> Vec<String> {
        let d = self.digits(j);
        let t = |k: usize| self.value_text(k, d[k]);
        let mut v = vec![t(0), t(5), t(6), t(7), t(4)];
        if with_seed {
            v.push(t(3));
        }
        v.extend([t(1), t(2)]);
        v
    }

    /// The text of factor `k`'s value `i`, as a row writes it.
    pub fn value_text(&self, k: usize, i: usize) -> String {
        match k {
            0 => self.scenario[i].clone(),
            1 => self.irregularity[i].clone(),
            2 => self.lateral_amplitude[i].to_string(),
            3 => self.seed[i].to_string(),
            4 => self.speed[i].to_string(),
            5 => self.cx[i].to_string(),
            6 => self.cy[i].to_string(),
            _ => self.cz[i].to_string(),
        }
    }
}

/// A validated map, ready to run.
pub struct MapStudy {
    pub spec: MapSpec,
    /// The backend label ([`crate::batch::Backend::label`]) the header records.
    pub engine: String,
    total: u64,
    /// Parameters per (irregularity, lateral amplitude) pair, index i_irr·n_lat + i_lat.
    params: Vec<Arc<Params>>,
    header: Header,
}

fn invalid(flag: &str, value: impl ToString, allowed: impl Into<String>) -> StudyError {
    StudyError::Invalid { flag: flag.into(), value: value.to_string(), allowed: allowed.into() }
}

impl MapStudy {
    /// Checks every factor value against `base` and prepares the parameter sets.
    pub fn new(mut spec: MapSpec, base: &Params, engine: &str) -> Result<MapStudy, StudyError> {
        let total = spec.len().ok_or_else(|| {
            invalid("the map", format!("{:?} values per factor", spec.sizes()), format!("at most {MAX_POINTS} points"))
        })?;
        for (k, n) in spec.sizes().iter().enumerate() {
            if *n == 0 {
                return Err(invalid(&format!("--{}", FACTORS[k]), "(empty)", "at least one value"));
            }
        }
        for s in spec.scenario.iter_mut() {
            let sc = base.scenario(s).map_err(|_| {
                let names: Vec<&str> = base.scenario.iter().map(|x| x.name.as_str()).collect();
                invalid("--scenario", &*s, format!("one of {}", names.join(", ")))
            })?;
            *s = sc.name.clone();
        }
        for v in &spec.irregularity {
            crate::track::parse_vertical(v).map_err(|e| invalid("--irregularity", v, e))?;
        }
        for &a in &spec.lateral_amplitude {
            if !(a.is_finite() && a >= 0.0) {
                return Err(invalid("--lateral-amplitude", a, "finite and >= 0 m"));
            }
        }
        for &v in &spec.speed {
            if !(v.is_finite() && v > 0.0 && v <= 150.0) {
                return Err(invalid("--speed", v, "0 < value <= 150 m/s"));
            }
            // The run limits (steps, track table nodes) of every speed, before any work:
            // checked per block, a slow speed late in the map failed after rows were out.
            crate::params::limits::check_run(base, v)
                .map_err(|e| invalid("--speed", v, format!("a speed whose run the limits allow ({e})")))?;
        }
        let d = &base.dampers;
        for (flag, vals) in [("--cx", &spec.cx), ("--cy", &spec.cy), ("--cz", &spec.cz)] {
            for &v in vals {
                if !(v.is_finite() && v >= d.lower && v <= d.upper) {
                    return Err(invalid(
                        flag,
                        v,
                        format!("{} <= value <= {} N s/m (dampers.lower, dampers.upper)", d.lower, d.upper),
                    ));
                }
            }
        }
        let mut params = Vec::new();
        for irr in &spec.irregularity {
            for &lat in &spec.lateral_amplitude {
                let mut p = base.clone();
                p.track.vertical = VerticalLevel::Name(irr.clone());
                p.track.lateral_amplitude = lat;
                p.validate().map_err(SimError::from)?;
                params.push(Arc::new(p));
            }
        }
        let spec_json = json!({
            "scenario": spec.scenario, "track.vertical": spec.irregularity,
            "track.lateral_amplitude": spec.lateral_amplitude, "seed": spec.seed, "speed": spec.speed,
            "cx": spec.cx, "cy": spec.cy, "cz": spec.cz,
            "backend": engine, "params_fnv1a": super::params_hash(base),
        });
        let header = Header::new("map", spec_json, Shard::ALL, total, COLUMNS.iter().map(|c| c.to_string()).collect());
        Ok(MapStudy { spec, engine: engine.to_string(), total, params, header })
    }

    pub fn total(&self) -> u64 {
        self.total
    }

    /// The study's header for shard `shard`.
    pub fn header(&self, shard: Shard) -> Header {
        self.header.with_shard(shard)
    }

    /// The candidate of point j.
    pub fn candidate(&self, j: u64) -> Candidate {
        let d = self.spec.digits(j);
        let s = &self.spec;
        let p = self.params[d[1] * s.lateral_amplitude.len() + d[2]].clone();
        let mut c = Candidate::new(p, &s.scenario[d[0]]).expect("scenario checked in MapStudy::new");
        c.seed = s.seed[d[3]];
        c.realisation = 0;
        c.speed = s.speed[d[4]];
        c.dampers = [s.cx[d[5]], s.cy[d[6]], s.cz[d[7]]];
        c
    }

    /// The input texts of point j, in [`COLUMNS`] order.
    pub fn input(&self, j: u64) -> Vec<String> {
        self.spec.input_text(j, true)
    }

    /// Evaluates the points of `shard` in blocks through `eval`; `sink` gets each row in
    /// study order.
    pub fn run<E, S>(&self, shard: Shard, block: usize, eval: &mut E, mut sink: S) -> Result<(), StudyError>
    where
        E: FnMut(&[Candidate]) -> Result<Vec<Outcome>, SimError>,
        S: FnMut(u64, Row) -> Result<(), StudyError>,
    {
        stream(self.total, shard, block, |j| self.candidate(j), eval, |j, _c, o| sink(j, Row::new(self.input(j), o)))
    }
}

/// `map --compare B`: every point of the map against design B on the same track at the
/// same speed. A group is every factor but the seed; its pairs are its seeds:
/// d_i = Γw(point at seed i) − Γw(B at seed i), a failed run leaving its pair out.
#[derive(Clone, Debug)]
pub struct MapComparison {
    /// Design B, N s/m.
    pub design: [f64; 3],
    /// The map with its first seed only: point g of it is group g.
    pub groups: MapSpec,
    /// The paired comparison of each group, in group order.
    pub paired: Vec<super::stats::Paired>,
    /// Seeds of the map: the pairs of a group where every run ended.
    pub seeds: usize,
}

impl MapStudy {
    /// The study of design `b` at every scenario, track, seed and speed of this map (the
    /// pairs of [`compare`]); a damper out of bounds is an error naming `--compare`.
    pub fn compared(&self, b: [f64; 3], base: &Params) -> Result<MapStudy, StudyError> {
        let spec = MapSpec { cx: vec![b[0]], cy: vec![b[1]], cz: vec![b[2]], ..self.spec.clone() };
        MapStudy::new(spec, base, &self.engine).map_err(|e| match e {
            StudyError::Invalid { value, allowed, .. } => {
                StudyError::Invalid { flag: "--compare".into(), value, allowed }
            }
            e => e,
        })
    }
}

/// Pairs the map's Γw (`wear`, point order, NaN where a run failed) with design `b`'s
/// (`reference`, in the point order of [`MapStudy::compared`]) over the seeds.
pub fn compare(spec: &MapSpec, wear: &[f64], reference: &[f64], b: [f64; 3]) -> MapComparison {
    let groups = MapSpec { seed: vec![spec.seed[0]], ..spec.clone() };
    let rspec = MapSpec { cx: vec![b[0]], cy: vec![b[1]], cz: vec![b[2]], ..spec.clone() };
    let ng = groups.len().unwrap_or(0);
    let paired = (0..ng)
        .map(|g| {
            let mut d = groups.digits(g);
            let (a, r): (Vec<f64>, Vec<f64>) = (0..spec.seed.len())
                .map(|i| {
                    d[3] = i;
                    let mut dr = d;
                    dr[5..].fill(0);
                    (wear[spec.index_of(&d) as usize], reference[rspec.index_of(&dr) as usize])
                })
                .unzip();
            super::stats::paired(&a, &r)
        })
        .collect();
    MapComparison { design: b, groups, paired, seeds: spec.seed.len() }
}

/// The input columns of a comparison group (the map's, without the seed).
pub const GROUP_COLUMNS: [&str; 7] =
    ["scenario", "cx", "cy", "cz", "speed", "track.vertical", "track.lateral_amplitude"];

impl MapComparison {
    /// The input texts of group g, in [`GROUP_COLUMNS`] order.
    pub fn input(&self, g: u64) -> Vec<String> {
        self.groups.input_text(g, false)
    }

    /// The table: CSV, one line per group.
    pub fn csv(&self) -> String {
        let mut s = GROUP_COLUMNS.join(",");
        s.push_str(",pairs,wear_difference_mean_N,wear_difference_sd_N,wear_difference_se_N,ci95_low_N,ci95_high_N,compared_lower,paired_t,p_two_sided\n");
        for (g, p) in self.paired.iter().enumerate() {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{}\n",
                self.input(g as u64).join(","),
                p.n,
                p.mean,
                p.std,
                p.se,
                p.ci95[0],
                p.ci95[1],
                p.b_lower,
                p.t,
                p.p_two_sided
            ));
        }
        s
    }

    /// The table as JSON: the compared design and one object per group (its inputs and
    /// the `montecarlo --compare` block).
    pub fn json(&self) -> serde_json::Value {
        let groups: Vec<serde_json::Value> = self
            .paired
            .iter()
            .enumerate()
            .map(|(g, p)| {
                let mut v = super::montecarlo::compare_json(self.design, p);
                let input: serde_json::Map<String, serde_json::Value> =
                    GROUP_COLUMNS.iter().zip(self.input(g as u64)).map(|(c, t)| (c.to_string(), json!(t))).collect();
                v["input"] = json!(input);
                v
            })
            .collect();
        json!({"damping": self.design, "seeds": self.seeds, "groups": groups,
            "difference": "Gamma_w of the map's point minus Gamma_w of the compared design, same scenario, track, seed and speed; pairs over the seeds"})
    }

    /// Mean differences per group (NaN where no pair ran), for the charts.
    pub fn means(&self) -> Vec<f64> {
        self.paired.iter().map(|p| p.mean).collect()
    }
}

/// Figure 2 data from the rows of the whole map: Γw against the damper that varies
/// (Cy if none does), one line per speed, one panel per irregularity level. None when a
/// factor other than those four varies or more than one damper does.
pub fn figure2(spec: &MapSpec, rows: &[Row]) -> Option<Figure2> {
    figure2_of(spec, &wear_of(rows), "wear Γw (N)")
}

/// Γw of every row, NaN where the run failed.
fn wear_of(rows: &[Row]) -> Vec<f64> {
    rows.iter().map(|r| if r.is_ok() { r.wear } else { f64::NAN }).collect()
}

/// [`figure2`] of any quantity per point (`values` in point order, NaN for none), its
/// axis called `y_desc`.
pub fn figure2_of(spec: &MapSpec, values: &[f64], y_desc: &str) -> Option<Figure2> {
    let v = spec.varying();
    if values.len() as u64 != spec.len().unwrap_or(0) || v.iter().any(|k| ![1, 4, 5, 6, 7].contains(k)) {
        return None;
    }
    let dampers: Vec<usize> = v.iter().copied().filter(|k| *k >= 5).collect();
    if dampers.len() > 1 {
        return None;
    }
    let xk = dampers.first().copied().unwrap_or(6);
    let s = spec;
    let nx = s.sizes()[xk];
    let x_labels =
        (0..nx).map(|i| format!("d{} ({} = {})", i + 1, damper_name(xk), sci(spec.factor_value(xk, i)))).collect();
    let panels = (0..s.irregularity.len())
        .map(|ii| Panel {
            title: format!("{} irregularity", s.irregularity[ii]),
            lines: (0..s.speed.len())
                .map(|iv| Line {
                    label: format!("{} m/s", s.speed[iv]),
                    y: (0..nx)
                        .map(|ix| {
                            let mut d = [0usize; 8];
                            d[1] = ii;
                            d[4] = iv;
                            d[xk] = ix;
                            values[spec.index_of(&d) as usize]
                        })
                        .collect(),
                })
                .collect(),
        })
        .collect();
    Some(Figure2 { x_name: FACTORS[xk].to_string(), y_desc: y_desc.to_string(), x_labels, panels })
}

/// Heat map of Γw over the two varying factors (the slower one on the y axis), from the
/// rows of the whole map; None unless exactly two factors vary.
pub fn heatmap(spec: &MapSpec, rows: &[Row]) -> Option<HeatMap> {
    heatmap_of(spec, &wear_of(rows), "Γw")
}

/// [`heatmap`] of any quantity per point (`values` in point order, NaN for none), called
/// `z_name` (in N) at its marked minimum.
pub fn heatmap_of(spec: &MapSpec, values: &[f64], z_name: &str) -> Option<HeatMap> {
    let v = spec.varying();
    if v.len() != 2 || values.len() as u64 != spec.len().unwrap_or(0) {
        return None;
    }
    let (ky, kx) = (v[0], v[1]);
    let sizes = spec.sizes();
    let labels = |k: usize| (0..sizes[k]).map(|i| spec.value_text(k, i)).collect::<Vec<_>>();
    let z = (0..sizes[ky])
        .map(|iy| {
            (0..sizes[kx])
                .map(|ix| {
                    let mut d = [0usize; 8];
                    d[ky] = iy;
                    d[kx] = ix;
                    values[spec.index_of(&d) as usize]
                })
                .collect()
        })
        .collect();
    Some(HeatMap {
        z_name: z_name.into(),
        x_name: FACTORS[kx].into(),
        y_name: FACTORS[ky].into(),
        x_labels: labels(kx),
        y_labels: labels(ky),
        z,
    })
}

fn damper_name(k: usize) -> &'static str {
    ["Cx", "Cy", "Cz"][k - 5]
}

/// `1e5` style labels for dampers: 0, 1e3, 2.5e4.
pub fn sci(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    let m = (m * 1000.0).round() / 1000.0;
    format!("{m}e{e}")
}

/// Data of a Figure 2 style chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure2 {
    pub x_name: String,
    /// The y axis: `wear Γw (N)` for a map's own chart.
    pub y_desc: String,
    pub x_labels: Vec<String>,
    pub panels: Vec<Panel>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub lines: Vec<Line>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub label: String,
    /// Γw (N) at each x; NaN where the run failed.
    pub y: Vec<f64>,
}

/// Γw over two factors: `z[iy][ix]`, NaN where the run failed.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMap {
    /// What z is (`Γw`), in N.
    pub z_name: String,
    pub x_name: String,
    pub y_name: String,
    pub x_labels: Vec<String>,
    pub y_labels: Vec<String>,
    pub z: Vec<Vec<f64>>,
}

impl HeatMap {
    /// (iy, ix) of the smallest finite value.
    pub fn argmin(&self) -> Option<(usize, usize)> {
        let mut best: Option<(usize, usize, f64)> = None;
        for (iy, row) in self.z.iter().enumerate() {
            for (ix, &v) in row.iter().enumerate() {
                if v.is_finite() && best.is_none_or(|b| v < b.2) {
                    best = Some((iy, ix, v));
                }
            }
        }
        best.map(|b| (b.0, b.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GPU f32 and GPU f64 give different numbers: their headers are different studies,
    /// and `merge` refuses to join their shards.
    #[test]
    fn gpu_precisions_are_different_studies() {
        use crate::batch::{Backend, Precision};
        use crate::study::record::{Format, StudyFile};
        let p = Params::defaults();
        let study = |prec| MapStudy::new(MapSpec::figure2(&p), &p, &Backend::Gpu.label(prec)).unwrap();
        let (a, b) = (study(Precision::F32), study(Precision::F64));
        assert_eq!(a.header(Shard::ALL).spec["backend"], "gpu-f32");
        assert_ne!(a.header(Shard::ALL).id, b.header(Shard::ALL).id);
        // Each file holds its shard's 30 rows, so only the studies differ.
        let row =
            crate::study::Row::from_csv("P1,1e5,0,1e5,20,1,ideal,0,1,1,1,1,ok,0,0,0,0,0,NaN,0", COLUMNS.len()).unwrap();
        let file = |m: &MapStudy, index| StudyFile {
            header: m.header(Shard { index, count: 2 }),
            format: Format::Csv,
            rows: vec![row.clone(); 30],
        };
        let e = crate::study::merge::merge(vec![("a.csv".into(), file(&a, 1)), ("b.csv".into(), file(&b, 2))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("different studies") && e.contains("gpu-f32") && e.contains("gpu-f64"), "{e}");
    }

    #[test]
    fn figure2_default_has_60_points_in_documented_order() {
        let p = Params::defaults();
        let m = MapStudy::new(MapSpec::figure2(&p), &p, "simd").unwrap();
        assert_eq!(m.total(), 3 * 5 * 4);
        // cz fastest, then cy: point 1 is the next Cy, point 4 the next speed, 20 the next level.
        assert_eq!(m.candidate(1).dampers, [1e5, 1e3, 1e5]);
        assert_eq!(m.candidate(4).speed, 30.0);
        assert_eq!(m.candidate(20).params.track.vertical, VerticalLevel::Name("low".into()));
        assert_eq!(m.candidate(59).params.track.lateral_amplitude, 0.0);
        for j in 0..m.total() {
            assert_eq!(m.spec.index_of(&m.spec.digits(j)), j);
        }
        assert_eq!(m.input(5), ["P1", "100000", "1000", "100000", "30", "1", "ideal", "0"]);
    }

    #[test]
    fn bad_factor_values_name_the_flag() {
        let p = Params::defaults();
        let mut s = MapSpec::figure2(&p);
        s.cy.push(6e5);
        let e = MapStudy::new(s, &p, "simd").err().unwrap().to_string();
        assert!(e.contains("--cy") && e.contains("600000") && e.contains("500000"), "{e}");
        let mut s = MapSpec::figure2(&p);
        s.scenario = vec!["P9".into()];
        let e = MapStudy::new(s, &p, "simd").err().unwrap().to_string();
        assert!(e.contains("--scenario") && e.contains("P9") && e.contains("P5"), "{e}");
        let mut s = MapSpec::figure2(&p);
        s.irregularity = vec!["rough".into()];
        assert!(MapStudy::new(s, &p, "simd").err().unwrap().to_string().contains("--irregularity rough"));
        let mut s = MapSpec::figure2(&p);
        s.speed = vec![0.0];
        assert!(MapStudy::new(s, &p, "simd").err().unwrap().to_string().contains("--speed 0"));
    }

    #[test]
    fn heatmap_argmin_skips_failed_cells() {
        let h = HeatMap {
            z_name: "Γw".into(),
            x_name: "cx".into(),
            y_name: "cy".into(),
            x_labels: vec!["a".into(), "b".into()],
            y_labels: vec!["c".into(), "d".into()],
            z: vec![vec![3.0, f64::NAN], vec![2.0, 5.0]],
        };
        assert_eq!(h.argmin(), Some((1, 0)));
    }
}
