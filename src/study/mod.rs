//! Studies: many runs of a scene scored against each other, and the measurement of the
//! step's cost against $N$. The command line drives them (`sph1d sweep`, `sph1d
//! scaling`); this layer computes and returns what they find.
//!
//! - [`plan`]: a sweep's combinations of settings ([`plan::SweepPlan`]), checked before
//!   any run, and its rows with how each run ended;
//! - [`execute`]: runs the rows, one or several at a time, each in its own pool and
//!   folder, and returns them, reporting each to a progress sink;
//! - [`pareto`]: the front of wall time against $L_1(\rho)$, and the sweep figure's
//!   series;
//! - [`convergence`]: the orders $p$ of $L_1 \propto N^{-p}$ per series;
//! - [`phase_spread`]: the spread of the norms over where the interfaces fall in the
//!   lattice (`interface_phase`);
//! - [`shard`]: a sweep spread over machines, and the merge of its shards;
//! - [`scaling`]: the time per step and per neighbour search against $N$;
//! - [`fit`]: the least-squares power law behind the orders and the exponents;
//! - [`table`]: the one CSV writer of every study's table.

pub mod convergence;
pub mod execute;
pub mod fit;
pub mod pareto;
pub mod phase_spread;
pub mod plan;
pub mod scaling;
pub mod shard;
pub mod table;
