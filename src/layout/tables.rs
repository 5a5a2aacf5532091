//! Flat track tables: every Hermite table of a batch in one node array, addressed by
//! per-table descriptors. This is the layout a GPU storage buffer takes as-is, and one
//! generic function, [`hermite_sample`], samples it for every backend.

use crate::track::hermite::{interpolate, segment, HermiteTable};
use crate::track::TrackRealisation;

/// Tables per track realisation: left rail z, right rail z, lateral alignment y.
pub const TABLES_PER_TRACK: usize = 3;

/// Where one table lives in [`TrackTables::nodes`] and its grid.
///
/// Node k (0 ≤ k < `len`) has its value at `nodes[2 (offset + k)]` and its slope d/ds at
/// `nodes[2 (offset + k) + 1]`; the node sits at arc length `s0 + k h` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableDesc {
    pub offset: usize,
    pub len: usize,
    pub s0: f64,
    pub h: f64,
}

/// All the tables of a batch. Realisation r owns tables `3r` (z left), `3r + 1`
/// (z right) and `3r + 2` (y).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackTables {
    /// Interleaved (value, slope) pairs of every table.
    pub nodes: Vec<f64>,
    pub tables: Vec<TableDesc>,
}

impl TrackTables {
    /// Appends one realisation's three tables; returns its realisation index.
    pub fn push(&mut self, t: &TrackRealisation) -> usize {
        let r = self.tables.len() / TABLES_PER_TRACK;
        for table in [&t.z[0], &t.z[1], &t.y] {
            self.push_table(table);
        }
        r
    }

    fn push_table(&mut self, t: &HermiteTable) {
        let offset = self.nodes.len() / 2;
        self.nodes.reserve(2 * t.len());
        for (v, d) in t.value.iter().zip(&t.slope) {
            self.nodes.push(*v);
            self.nodes.push(*d);
        }
        self.tables.push(TableDesc { offset, len: t.len(), s0: t.s0, h: t.h });
    }

    /// The tables of these realisations, in order.
    pub fn from_realisations<'a>(ts: impl IntoIterator<Item = &'a TrackRealisation>) -> TrackTables {
        let mut out = TrackTables::default();
        for t in ts {
            out.push(t);
        }
        out
    }

    /// Number of realisations held.
    pub fn realisations(&self) -> usize {
        self.tables.len() / TABLES_PER_TRACK
    }

    /// Value and slope of table `table` at arc length `s`.
    #[inline(always)]
    pub fn sample(&self, table: usize, s: f64) -> (f64, f64) {
        hermite_sample(&self.nodes, &self.tables[table], s)
    }
}

/// Value and derivative d/ds at arc length `s` (m) of the table `d` in `nodes`.
///
/// The same segment search and interpolation as [`HermiteTable::eval`] (whose
/// documentation gives the clamping and NaN rules), so flat and nested tables give the
/// same bits.
#[inline(always)]
pub fn hermite_sample(nodes: &[f64], d: &TableDesc, s: f64) -> (f64, f64) {
    let (k, u, inside) = segment(d.s0, d.h, d.len, s);
    let i = 2 * (d.offset + k);
    interpolate([nodes[i], nodes[i + 1], nodes[i + 2], nodes[i + 3]], d.h, u, inside, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    /// Flat sampling is bit for bit the nested table's `eval`, on the grid, between nodes,
    /// outside and at non-finite s, for every table of a real realisation.
    #[test]
    fn flat_equals_nested_bit_for_bit() {
        let mut p = Params::defaults();
        p.track.lateral_amplitude = 1e-3;
        let a = TrackRealisation::build(&p.track, 3, 1, 150.0).unwrap();
        let b = TrackRealisation::build(&p.track, 4, 0, 90.0).unwrap();
        let flat = TrackTables::from_realisations([&a, &b]);
        assert_eq!(flat.realisations(), 2);
        for (r, t) in [&a, &b].iter().enumerate() {
            for (j, nested) in [&t.z[0], &t.z[1], &t.y].iter().enumerate() {
                for k in 0..3000 {
                    let s = -5.0 + k as f64 * 0.0537;
                    assert_eq!(flat.sample(3 * r + j, s), nested.eval(s), "table {r}.{j} at {s}");
                }
                let (v, d) = flat.sample(3 * r + j, f64::NAN);
                assert!(v.is_nan() && d.is_nan());
            }
        }
    }
}
