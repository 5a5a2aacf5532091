//! Damper design: the batch objective function the optimiser sees ([`problem`]) and the
//! paper's optimisation-and-speed-search procedure with checkpoints ([`procedure`]), and
//! the spread of its results over optimiser seeds ([`seeds`]).

pub mod checkpoint;
pub mod ensemble;
pub mod lockstep;
pub mod problem;
pub mod procedure;
pub mod seeds;
