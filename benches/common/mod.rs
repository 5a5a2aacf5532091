//! Workloads shared by the benches (included with `#[path]`; a bench file is its own crate).

use bogieopt::params::Params;
use bogieopt::sim::Candidate;
use std::sync::Arc;

/// Candidates on P1..P5 with varied dampers, 5 m of track each plus the 0.3 s filter tail
/// (≈ 770–1000 steps).
pub fn candidates(n: usize) -> Vec<Candidate> {
    candidates_on(n, bogieopt::params::Geometry::Paper)
}

/// [`candidates`] with contact geometry `geometry`.
pub fn candidates_on(n: usize, geometry: bogieopt::params::Geometry) -> Vec<Candidate> {
    candidates_of(n, geometry, bogieopt::params::Model::Wheelset)
}

/// [`candidates`] with contact geometry `geometry` and vehicle model `model`.
pub fn candidates_of(n: usize, geometry: bogieopt::params::Geometry, model: bogieopt::params::Model) -> Vec<Candidate> {
    let mut p = Params::defaults();
    p.contact.geometry = geometry;
    p.vehicle.model = model;
    p.track.run_in = 0.0;
    p.track.length = 5.0;
    let p = Arc::new(p);
    (0..n)
        .map(|k| {
            let mut c = Candidate::new(p.clone(), ["P1", "P2", "P3", "P4", "P5"][k % 5]).unwrap();
            c.dampers = [1e5 + 1e3 * (k % 97) as f64, 1e3 * (k % 13) as f64, 1e5];
            c
        })
        .collect()
}
