//! Charts of the studies, each as PNG bytes and SVG text from one drawing routine:
//! Figure 2 style lines (Γw against d_i, one line per speed, one panel per irregularity
//! level), a heat map of Γw over two factors with the optimum marked, histograms of Γw, Γc
//! and Γs over realisations, and the convergence of the running mean of Γw with its 95 %
//! interval. Text uses the bundled font (see `figure.rs`).

use crate::study::map::{Figure2, HeatMap};
use crate::study::stats::RunningPoint;
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

const FONT: &str = "sans-serif";
/// Matplotlib "tab10", colour-blind tolerant.
const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn pe<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotters: {e}")
}

/// Something drawn the same way on any plotters backend.
trait Chart {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// The chart as (PNG bytes, SVG text).
fn render<C: Chart>(c: &C) -> Result<(Vec<u8>, String)> {
    super::figure::ensure_font()?;
    let (w, h) = c.size();
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(pe)?;
        c.draw(&root)?;
        root.present().map_err(pe)?;
    }
    let png = crate::io::encode_png(w, h, &rgb, "the chart")?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(pe)?;
        c.draw(&root)?;
        root.present().map_err(pe)?;
    }
    Ok((png, svg))
}

/// Finite range of `v` with 5 % margins (a unit range around a constant).
fn range(v: impl Iterator<Item = f64>, from_zero: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return None;
    }
    if from_zero && lo >= 0.0 {
        lo = 0.0;
    }
    // A spread below 1e-9 relative is rounding, not a trend: draw it as a constant.
    if hi - lo <= 1e-9 * hi.abs().max(lo.abs()) {
        let d = if hi == 0.0 { 1.0 } else { hi.abs() * 0.05 };
        return Some((lo - d, hi + d));
    }
    let m = 0.05 * (hi - lo);
    Some((if from_zero && lo == 0.0 { 0.0 } else { lo - m }, hi + m))
}

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}").trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

struct Fig2<'a>(&'a Figure2, &'a str);

impl Chart for Fig2<'_> {
    fn size(&self) -> (u32, u32) {
        (420 * self.0.panels.len().max(1) as u32 + 60, 520)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let f = self.0;
        let (title, body) = root.split_vertically(40);
        title.draw_text(self.1, &TextStyle::from((FONT, 18.0)).color(&BLACK), (20, 10)).map_err(pe)?;
        // One legend for all panels (the lines are the same speeds in each), right of the title.
        let (tw, _) = title.estimate_text_size(self.1, &TextStyle::from((FONT, 18.0))).map_err(pe)?;
        let mut x = 40 + tw as i32;
        if let Some(p) = f.panels.first() {
            for (li, l) in p.lines.iter().enumerate() {
                let c = TAB10[li % 10];
                title.draw(&PathElement::new(vec![(x, 20), (x + 22, 20)], c.stroke_width(3))).map_err(pe)?;
                title.draw(&Circle::new((x + 11, 20), 4, c.filled())).map_err(pe)?;
                let style = TextStyle::from((FONT, 14.0)).color(&BLACK);
                title.draw_text(&l.label, &style, (x + 28, 12)).map_err(pe)?;
                x += 40 + title.estimate_text_size(&l.label, &style).map_err(pe)?.0 as i32;
            }
        }
        let panels = body.split_evenly((1, f.panels.len().max(1)));
        let nx = f.x_labels.len();
        for (p, area) in f.panels.iter().zip(&panels) {
            let (lo, hi) = range(p.lines.iter().flat_map(|l| l.y.iter().copied()), false).unwrap_or((0.0, 1.0));
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, (FONT, 17.0))
                .margin(12)
                .x_label_area_size(70)
                .y_label_area_size(70)
                .build_cartesian_2d(-0.3f64..(nx as f64 - 0.7), lo..hi)
                .map_err(pe)?;
            let labels = f.x_labels.clone();
            let xfmt = move |x: &f64| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .x_labels(nx.max(2) * 4 + 1)
                .x_label_formatter(&xfmt)
                .y_label_formatter(&|v| fmt_num(*v))
                .y_desc(&f.y_desc)
                .x_desc(format!("damper set d_i ({})", f.x_name))
                .label_style((FONT, 12.0))
                .axis_desc_style((FONT, 14.0))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(225, 225, 225))
                .draw()
                .map_err(pe)?;
            for (li, l) in p.lines.iter().enumerate() {
                let c = TAB10[li % 10];
                let pts: Vec<(f64, f64)> =
                    l.y.iter().enumerate().filter(|(_, y)| y.is_finite()).map(|(i, &y)| (i as f64, y)).collect();
                chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2))).map_err(pe)?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(pe)?;
            }
        }
        Ok(())
    }
}

/// Figure 2 style chart: (PNG, SVG).
pub fn figure2(f: &Figure2, title: &str) -> Result<(Vec<u8>, String)> {
    render(&Fig2(f, title))
}

/// A viridis-like colour for t in [0, 1] (linear between five anchors of matplotlib's
/// viridis).
fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (A[i], A[i + 1]);
    let m = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

struct Heat<'a>(&'a HeatMap, &'a str);

impl Chart for Heat<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let h = self.0;
        let (main, bar) = root.split_horizontally(800);
        let (nx, ny) = (h.x_labels.len(), h.y_labels.len());
        let (lo, hi) = range(h.z.iter().flatten().copied(), false).unwrap_or((0.0, 1.0));
        let mut chart = ChartBuilder::on(&main)
            .caption(self.1, (FONT, 18.0))
            .margin(15)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
            .map_err(pe)?;
        let lab = |labels: Vec<String>| {
            move |v: &f64| {
                let i = v - 0.5;
                if (i - i.round()).abs() < 1e-6 && i >= 0.0 && (i.round() as usize) < labels.len() {
                    labels[i.round() as usize].clone()
                } else {
                    String::new()
                }
            }
        };
        let (fx, fy) = (lab(h.x_labels.clone()), lab(h.y_labels.clone()));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx * 2 + 1)
            .y_labels(ny * 2 + 1)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_desc(&h.x_name)
            .y_desc(&h.y_name)
            .label_style((FONT, 12.0))
            .axis_desc_style((FONT, 14.0))
            .draw()
            .map_err(pe)?;
        for (iy, row) in h.z.iter().enumerate() {
            chart
                .draw_series(row.iter().enumerate().map(|(ix, &v)| {
                    let c = if v.is_finite() { viridis((v - lo) / (hi - lo)) } else { RGBColor(200, 200, 200) };
                    Rectangle::new([(ix as f64, iy as f64), (ix as f64 + 1.0, iy as f64 + 1.0)], c.filled())
                }))
                .map_err(pe)?;
        }
        if let Some((iy, ix)) = h.argmin() {
            let (cx, cy) = (ix as f64 + 0.5, iy as f64 + 0.5);
            chart.draw_series(std::iter::once(Circle::new((cx, cy), 9, RED.stroke_width(3)))).map_err(pe)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("min {} = {} N", h.z_name, fmt_num(h.z[iy][ix])),
                    (cx, cy),
                    TextStyle::from((FONT, 13.0)).color(&RED),
                )))
                .map_err(pe)?;
        }
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(60)
            .margin_bottom(75)
            .margin_right(5)
            .y_label_area_size(0)
            .right_y_label_area_size(55)
            .build_cartesian_2d(0f64..1.0, lo..hi)
            .map_err(pe)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_label_formatter(&|v| fmt_num(*v))
            .label_style((FONT, 11.0))
            .draw()
            .map_err(pe)?;
        let steps = 100;
        cb.draw_series((0..steps).map(|i| {
            let a = lo + (hi - lo) * i as f64 / steps as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], viridis(i as f64 / (steps - 1) as f64).filled())
        }))
        .map_err(pe)?;
        Ok(())
    }
}

/// Heat map of Γw with the optimum circled: (PNG, SVG).
pub fn heatmap(h: &HeatMap, title: &str) -> Result<(Vec<u8>, String)> {
    render(&Heat(h, title))
}

/// One histogram panel: values, title, axis label, and marked values (label, x).
pub struct HistPanel<'a> {
    pub values: &'a [f64],
    pub title: String,
    pub x_desc: String,
    pub marks: Vec<(String, f64)>,
}

struct Hist<'a>(&'a [HistPanel<'a>]);

impl Chart for Hist<'_> {
    fn size(&self) -> (u32, u32) {
        (420 * self.0.len().max(1) as u32, 420)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let areas = root.split_evenly((1, self.0.len().max(1)));
        for (p, area) in self.0.iter().zip(&areas) {
            let (lo, hi) = range(p.values.iter().copied(), false).unwrap_or((0.0, 1.0));
            let bins = 40usize;
            let w = (hi - lo) / bins as f64;
            let mut counts = vec![0u64; bins];
            for &v in p.values.iter().filter(|v| v.is_finite()) {
                counts[(((v - lo) / w) as usize).min(bins - 1)] += 1;
            }
            let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, (FONT, 15.0))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(55)
                .build_cartesian_2d(lo..hi, 0f64..top)
                .map_err(pe)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .x_label_formatter(&|v| fmt_num(*v))
                .y_label_formatter(&|v| fmt_num(*v))
                .x_desc(&p.x_desc)
                .y_desc("realisations")
                .label_style((FONT, 11.0))
                .axis_desc_style((FONT, 13.0))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(230, 230, 230))
                .draw()
                .map_err(pe)?;
            chart
                .draw_series(counts.iter().enumerate().map(|(i, &c)| {
                    let x0 = lo + w * i as f64;
                    Rectangle::new([(x0, 0.0), (x0 + w, c as f64)], TAB10[0].mix(0.75).filled())
                }))
                .map_err(pe)?;
            for (mi, (label, x)) in p.marks.iter().enumerate() {
                if !(x.is_finite() && *x >= lo && *x <= hi) {
                    continue;
                }
                let c = TAB10[(mi + 1) % 10];
                chart
                    .draw_series(std::iter::once(PathElement::new(vec![(*x, 0.0), (*x, top)], c.stroke_width(2))))
                    .map_err(pe)?
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            }
            if !p.marks.is_empty() {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .label_font((FONT, 11.0))
                    .draw()
                    .map_err(pe)?;
            }
        }
        Ok(())
    }
}

/// Histograms side by side: (PNG, SVG).
pub fn histograms(panels: &[HistPanel]) -> Result<(Vec<u8>, String)> {
    render(&Hist(panels))
}

struct Conv<'a>(&'a [RunningPoint], &'a str, &'a str);

impl Chart for Conv<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 480)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let pts: Vec<&RunningPoint> =
            self.0.iter().filter(|p| p.ci95[0].is_finite() && p.ci95[1].is_finite()).collect();
        let nmax = pts.last().map(|p| p.n as f64).unwrap_or(10.0).max(3.0);
        // Leave the first few wide intervals out of the y range so the converged part is legible.
        let tail = &pts[pts.len().saturating_sub(pts.len() * 3 / 4 + 1)..];
        let (lo, hi) = range(tail.iter().flat_map(|p| [p.ci95[0], p.ci95[1], p.mean]), false).unwrap_or((0.0, 1.0));
        let mut chart = ChartBuilder::on(root)
            .caption(self.1, (FONT, 17.0))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(75)
            .build_cartesian_2d((2f64..nmax).log_scale(), lo..hi)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| fmt_num(*v))
            .y_label_formatter(&|v| fmt_num(*v))
            .x_desc("realisations N")
            .y_desc(self.2)
            .label_style((FONT, 12.0))
            .axis_desc_style((FONT, 14.0))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .draw()
            .map_err(pe)?;
        let clamp = |v: f64| v.clamp(lo, hi);
        let mut band: Vec<(f64, f64)> = pts.iter().map(|p| (p.n as f64, clamp(p.ci95[1]))).collect();
        band.extend(pts.iter().rev().map(|p| (p.n as f64, clamp(p.ci95[0]))));
        chart
            .draw_series(std::iter::once(Polygon::new(band, TAB10[0].mix(0.25).filled())))
            .map_err(pe)?
            .label("95 % CI of the mean")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], TAB10[0].mix(0.25).filled()));
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| (p.n as f64, clamp(p.mean))), TAB10[0].stroke_width(2)))
            .map_err(pe)?
            .label("running mean")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[0].stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .label_font((FONT, 12.0))
            .draw()
            .map_err(pe)?;
        Ok(())
    }
}

/// Running mean with its 95 % band against N (log axis): (PNG, SVG).
pub fn convergence(points: &[RunningPoint], title: &str, y_desc: &str) -> Result<(Vec<u8>, String)> {
    render(&Conv(points, title, y_desc))
}

/// The result, the threshold (m), the title, the ramp's envelope block (m; None: grid)
/// and the linear critical speed (m/s).
struct Hunting<'a>(&'a crate::study::critical::Critical, f64, &'a str, Option<f64>, Option<f64>);

impl Hunting<'_> {
    fn has_frequency(&self) -> bool {
        self.0.points.iter().any(|p| p.frequency_hz.is_some())
    }
}

impl Chart for Hunting<'_> {
    fn size(&self) -> (u32, u32) {
        (if self.has_frequency() { 1250 } else { 800 }, 480)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let pts = &self.0.points;
        let (v0, v1) = (pts.first().map_or(0.0, |p| p.speed), pts.last().map_or(1.0, |p| p.speed).max(1.0));
        let top = pts.iter().map(|p| p.max_lateral * 1e3).filter(|v| v.is_finite()).fold(self.1 * 2e3, f64::max);
        let (root, right) = if self.has_frequency() {
            let (l, r) = root.split_horizontally(800);
            (l, Some(r))
        } else {
            (root.clone(), None)
        };
        if let Some(area) = right {
            // The ramp's frequency per block: the bifurcation diagram's other half.
            let f: Vec<(f64, f64)> = pts.iter().filter_map(|p| p.frequency_hz.map(|f| (p.speed, f))).collect();
            let (_, f1) = range(f.iter().map(|p| p.1), true).unwrap_or((0.0, 1.0));
            let mut chart = ChartBuilder::on(&area)
                .caption("frequency of the lateral motion", (FONT, 15.0))
                .margin(15)
                .x_label_area_size(50)
                .y_label_area_size(55)
                .build_cartesian_2d(v0..v1, 0.0..f1)
                .map_err(pe)?;
            chart
                .configure_mesh()
                .x_desc("speed V (m/s)")
                .y_desc("frequency (Hz)")
                .label_style((FONT, 12.0))
                .axis_desc_style((FONT, 14.0))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(230, 230, 230))
                .draw()
                .map_err(pe)?;
            chart.draw_series(f.iter().map(|&p| Circle::new(p, 3, TAB10[0].filled()))).map_err(pe)?;
        }
        let mut chart = ChartBuilder::on(&root)
            .caption(self.2, (FONT, 17.0))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(65)
            .build_cartesian_2d(v0..v1, 0.0..top * 1.05)
            .map_err(pe)?;
        // The grid judges each constant speed after its settling run; the ramp's points are
        // blocks of its slowest ramp, at their mean speed.
        let y_desc = match self.3 {
            None => "largest |y| after settling (mm)".to_string(),
            Some(block) => format!("largest |y| per {block} m of the slowest ramp (mm)"),
        };
        chart
            .configure_mesh()
            .x_desc("speed V (m/s)")
            .y_desc(y_desc)
            .label_style((FONT, 12.0))
            .axis_desc_style((FONT, 14.0))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .draw()
            .map_err(pe)?;
        let thr = self.1 * 1e3;
        chart
            .draw_series(LineSeries::new([(v0, thr), (v1, thr)], TAB10[7].stroke_width(1)))
            .map_err(pe)?
            .label("threshold")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[7].stroke_width(1)));
        for (hunting, colour, label) in
            [(false, TAB10[0], "returns to the centre"), (true, TAB10[3], "hunts (or derails)")]
        {
            chart
                .draw_series(pts.iter().filter(|p| p.hunting == hunting).map(|p| {
                    let y = if p.max_lateral.is_finite() { p.max_lateral * 1e3 } else { top };
                    Circle::new((p.speed, y), 4, colour.filled())
                }))
                .map_err(pe)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, colour.filled()));
        }
        if let Some(v) = self.0.critical_speed {
            chart
                .draw_series(LineSeries::new([(v, 0.0), (v, top)], TAB10[3].stroke_width(2)))
                .map_err(pe)?
                .label(format!("critical speed {v:.2} m/s"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[3].stroke_width(2)));
        }
        if let Some(v) = self.4.filter(|v| *v >= v0 && *v <= v1) {
            chart
                .draw_series(LineSeries::new([(v, 0.0), (v, top)], TAB10[2].stroke_width(2)))
                .map_err(pe)?
                .label(format!("linear critical speed {v:.2} m/s"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[2].stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .label_font((FONT, 12.0))
            .draw()
            .map_err(pe)?;
        Ok(())
    }
}

/// Largest |y| against speed (after settling, or per `envelope` m block of the slowest
/// ramp: Some for the ramp method), the threshold (m), the critical speed and the linear
/// one (`linear`, m/s); beside it the ramp blocks' frequencies: (PNG, SVG).
pub fn critical_speed(
    c: &crate::study::critical::Critical,
    threshold: f64,
    envelope: Option<f64>,
    linear: Option<f64>,
    title: &str,
) -> Result<(Vec<u8>, String)> {
    render(&Hunting(c, threshold, title, envelope, linear))
}

/// Linear stability: the root locus (each oscillatory mode below 25 Hz as a point, Re λ
/// against its frequency, coloured by speed from blue to red) beside the least damping
/// ratio against speed with the critical speed marked: (PNG, SVG).
pub fn stability(r: &crate::study::stability::Stability, title: &str) -> Result<(Vec<u8>, String)> {
    render(&StabilityChart(r, title))
}

struct StabilityChart<'a>(&'a crate::study::stability::Stability, &'a str);

/// Highest frequency the root locus shows, Hz (the contact's vertical modes lie far above).
const LOCUS_MAX_HZ: f64 = 25.0;

impl Chart for StabilityChart<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 500)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let r = self.0;
        let (title, body) = root.split_vertically(40);
        title.draw_text(self.1, &TextStyle::from((FONT, 18.0)).color(&BLACK), (20, 10)).map_err(pe)?;
        let (left, right) = body.split_horizontally(560);
        let (v0, v1) = (r.points.first().map_or(0.0, |p| p.speed), r.points.last().map_or(1.0, |p| p.speed));
        let colour = |v: f64| {
            let t = if v1 > v0 { ((v - v0) / (v1 - v0)).clamp(0.0, 1.0) } else { 0.0 };
            let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
            RGBColor(lerp(TAB10[0].0, TAB10[3].0), lerp(TAB10[0].1, TAB10[3].1), lerp(TAB10[0].2, TAB10[3].2))
        };
        let locus: Vec<(f64, f64, f64)> = r
            .points
            .iter()
            .flat_map(|p| {
                p.modes
                    .iter()
                    .filter(|m| m.frequency_hz > 0.0 && m.frequency_hz <= LOCUS_MAX_HZ)
                    .map(move |m| (m.re, m.frequency_hz, p.speed))
            })
            .collect();
        let (x0, x1) = range(locus.iter().map(|p| p.0).chain([0.0]), false).unwrap_or((-1.0, 1.0));
        let mut chart = ChartBuilder::on(&left)
            .caption(format!("root locus (modes below {LOCUS_MAX_HZ} Hz; blue {v0} → red {v1} m/s)"), (FONT, 15.0))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..LOCUS_MAX_HZ)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("Re λ (1/s)")
            .y_desc("frequency Im λ / 2π (Hz)")
            .label_style((FONT, 12.0))
            .axis_desc_style((FONT, 14.0))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .draw()
            .map_err(pe)?;
        chart.draw_series(LineSeries::new([(0.0, 0.0), (0.0, LOCUS_MAX_HZ)], BLACK.stroke_width(1))).map_err(pe)?;
        chart.draw_series(locus.iter().map(|&(x, y, v)| Circle::new((x, y), 3, colour(v).filled()))).map_err(pe)?;
        let zeta: Vec<(f64, f64)> = r.points.iter().map(|p| (p.speed, p.least_damped().damping_ratio)).collect();
        let (z0, z1) = range(zeta.iter().map(|p| p.1).chain([0.0]), false).unwrap_or((-0.1, 0.1));
        let mut chart = ChartBuilder::on(&right)
            .caption("least damped mode", (FONT, 15.0))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(65)
            .build_cartesian_2d(v0..v1.max(v0 + 1.0), z0..z1)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("speed V (m/s)")
            .y_desc("damping ratio ζ (–)")
            // A tick at zero computed as ±1e-17 reads 0.
            .y_label_formatter(&|v| fmt_num(if v.abs() < 1e-12 { 0.0 } else { *v }))
            .label_style((FONT, 12.0))
            .axis_desc_style((FONT, 14.0))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .draw()
            .map_err(pe)?;
        chart.draw_series(LineSeries::new([(v0, 0.0), (v1, 0.0)], TAB10[7].stroke_width(1))).map_err(pe)?;
        chart
            .draw_series(LineSeries::new(zeta.clone(), TAB10[0].stroke_width(2)))
            .map_err(pe)?
            .label("least damping ratio")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[0].stroke_width(2)));
        if let (Some(v), Some(m)) = (r.critical_speed, &r.critical_mode) {
            chart
                .draw_series(LineSeries::new([(v, z0), (v, z1)], TAB10[3].stroke_width(2)))
                .map_err(pe)?
                .label(format!("linear critical speed {v:.2} m/s ({:.2} Hz)", m.frequency_hz))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], TAB10[3].stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .label_font((FONT, 12.0))
            .draw()
            .map_err(pe)?;
        Ok(())
    }
}

/// One run's trace (`simulate --plots`): the lateral displacement, the yaw and the wear
/// numbers against the distance run, each body a line (the bogie: leading and trailing
/// wheelset, frame), the flange clearance `gap` (m, None without one) marked on the first,
/// the evaluated window `window` (m of distance run) on every panel.
struct TraceChart<'a> {
    rows: &'a [crate::sim::TraceRow],
    bogie: bool,
    gap: Option<f64>,
    window: (f64, f64),
    title: &'a str,
}

/// A line of one panel: its label, colour and (s, value) points.
type TraceLine = (&'static str, RGBColor, Vec<(f64, f64)>);

impl TraceChart<'_> {
    /// The three panels: (y axis description, lines).
    fn panels(&self) -> [(&'static str, Vec<TraceLine>); 3] {
        let r = self.rows;
        let pick = |f: &dyn Fn(&crate::sim::TraceRow) -> f64| r.iter().map(|row| (row.s, f(row))).collect::<Vec<_>>();
        let lead = if self.bogie { "leading wheelset" } else { "wheelset" };
        let mut y: Vec<TraceLine> = vec![(lead, TAB10[0], pick(&|w| w.state.q[1] * 1e3))];
        let mut yaw: Vec<TraceLine> = vec![(lead, TAB10[0], pick(&|w| w.state.q[3] * 1e3))];
        let mut wear: Vec<TraceLine> = vec![
            ("left wheel", TAB10[0], pick(&|w| w.out.wear[0])),
            ("right wheel", TAB10[1], pick(&|w| w.out.wear[1])),
        ];
        if self.bogie {
            y.push(("trailing wheelset", TAB10[3], pick(&|w| w.trailing.q[1] * 1e3)));
            y.push(("frame", TAB10[7], pick(&|w| w.frame[0] * 1e3)));
            yaw.push(("trailing wheelset", TAB10[3], pick(&|w| w.trailing.q[3] * 1e3)));
            yaw.push(("frame", TAB10[7], pick(&|w| w.frame[4] * 1e3)));
            wear[0].0 = "leading, left";
            wear[1].0 = "leading, right";
            wear.push(("trailing, left", TAB10[3], pick(&|w| w.trailing_out.wear[0])));
            wear.push(("trailing, right", TAB10[4], pick(&|w| w.trailing_out.wear[1])));
        }
        [("lateral displacement y (mm)", y), ("yaw ψ, relative to the track (mrad)", yaw), ("wear number Tγ (N)", wear)]
    }
}

impl Chart for TraceChart<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 900)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let (title_area, body) = root.split_vertically(40);
        title_area.draw(&Text::new(self.title.to_string(), (20, 12), (FONT, 17.0).into_font())).map_err(pe)?;
        let (s0, s1) = range(self.rows.iter().map(|r| r.s), false).unwrap_or((0.0, 1.0));
        for (k, (area, (desc, lines))) in body.split_evenly((3, 1)).iter().zip(self.panels()).enumerate() {
            let mut values: Vec<f64> = lines.iter().flat_map(|l| l.2.iter().map(|p| p.1)).collect();
            if k == 0 {
                if let Some(g) = self.gap {
                    values.extend([-g * 1e3, g * 1e3]);
                }
            }
            let (lo, hi) = range(values.into_iter(), k == 2).unwrap_or((0.0, 1.0));
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(if k == 2 { 40 } else { 20 })
                .y_label_area_size(70)
                .build_cartesian_2d(s0..s1, lo..hi)
                .map_err(pe)?;
            chart
                .configure_mesh()
                .x_desc(if k == 2 { "distance run s (m)" } else { "" })
                .y_desc(desc)
                .x_label_formatter(&|v| fmt_num(*v))
                .y_label_formatter(&|v| fmt_num(*v))
                .label_style((FONT, 12.0))
                .axis_desc_style((FONT, 13.0))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(230, 230, 230))
                .draw()
                .map_err(pe)?;
            // The evaluated window: the objectives' integrals run between these.
            let (w0, w1) = self.window;
            let edge = TAB10[2].mix(0.7).stroke_width(1);
            for (i, x) in [w0, w1].into_iter().enumerate().filter(|(_, x)| *x >= s0 && *x <= s1) {
                let series = chart.draw_series(LineSeries::new([(x, lo), (x, hi)], edge)).map_err(pe)?;
                if i == 0 && k == 0 {
                    series
                        .label("evaluated window")
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], edge));
                }
            }
            if k == 0 {
                if let Some(g) = self.gap {
                    for (i, side) in [1.0, -1.0].into_iter().enumerate() {
                        let series = chart
                            .draw_series(LineSeries::new(
                                [(s0, side * g * 1e3), (s1, side * g * 1e3)],
                                TAB10[7].mix(0.6).stroke_width(1),
                            ))
                            .map_err(pe)?;
                        if i == 0 {
                            series.label("flange clearance").legend(|(x, y)| {
                                PathElement::new(vec![(x, y), (x + 18, y)], TAB10[7].mix(0.6).stroke_width(1))
                            });
                        }
                    }
                }
            }
            for (label, colour, points) in lines {
                chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(1)))
                    .map_err(pe)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .label_font((FONT, 11.0))
                .draw()
                .map_err(pe)?;
        }
        Ok(())
    }
}

/// One run's trace: y, ψ (relative to the track under each body) and the wheels' wear
/// numbers against the distance run, every body of the model, the flange clearance `gap`
/// (m) marked where the geometry has one and the evaluated `window` (m): (PNG, SVG).
pub fn trace(
    rows: &[crate::sim::TraceRow],
    bogie: bool,
    gap: Option<f64>,
    window: (f64, f64),
    title: &str,
) -> Result<(Vec<u8>, String)> {
    render(&TraceChart { rows, bogie, gap, window, title })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::map::{Line, Panel};

    #[test]
    fn charts_render_to_png_and_svg() {
        let f = Figure2 {
            y_desc: "wear Γw (N)".into(),
            x_name: "cy".into(),
            x_labels: vec!["d1".into(), "d2".into()],
            panels: vec![Panel {
                title: "low".into(),
                lines: vec![Line { label: "20 m/s".into(), y: vec![1.0, f64::NAN] }],
            }],
        };
        let (png, svg) = figure2(&f, "t").unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(svg.starts_with("<svg") && svg.contains("20 m/s"));
        let h = HeatMap {
            z_name: "Γw".into(),
            x_name: "cx".into(),
            y_name: "cy".into(),
            x_labels: vec!["a".into(), "b".into()],
            y_labels: vec!["c".into()],
            z: vec![vec![2.0, 1.0]],
        };
        let (_, svg) = heatmap(&h, "h").unwrap();
        assert!(svg.contains("min Γw = 1 N"), "the optimum is marked");
        let v: Vec<f64> = (0..100).map(f64::from).collect();
        let (png, _) = histograms(&[HistPanel {
            values: &v,
            title: "x".into(),
            x_desc: "N".into(),
            marks: vec![("mean".into(), 49.5)],
        }])
        .unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let c = crate::study::stats::convergence(&v, 20);
        let (_, svg) = convergence(&c, "c", "Γw (N)").unwrap();
        assert!(svg.contains("running mean"));
        // The hunting chart's axis says what its points are: the grid's settled speeds or
        // the ramp's blocks.
        use crate::study::critical::{Critical, SpeedPoint};
        let pt = |speed: f64, y: f64| SpeedPoint {
            speed,
            max_lateral: y,
            flange_contact_fraction: 0.0,
            hunting: y > 5e-4,
            status: "ok".into(),
            amplitude: None,
            frequency_hz: None,
        };
        let mut r = Critical {
            critical_speed: Some(30.0),
            stable_below: Some(29.0),
            points: vec![pt(20.0, 1e-4), pt(40.0, 2e-3)],
            ramp_readings: Vec::new(),
        };
        let (_, svg) = critical_speed(&r, 5e-4, None, None, "g").unwrap();
        assert!(svg.contains("after settling") && svg.contains("critical speed 30.00 m/s"));
        r.ramp_readings = vec![(0.5, Some(30.0))];
        let (_, svg) = critical_speed(&r, 5e-4, Some(50.0), Some(35.0), "r").unwrap();
        assert!(svg.contains("per 50 m of the slowest ramp") && !svg.contains("after settling"));
        assert!(svg.contains("linear critical speed 35.00 m/s"));
    }
}
