//! The three passes of a step, each over fixed blocks of cells in parallel and, inside a
//! block, eight cells at a time on the lanes of the form chosen at run time
//! ([`crate::lanes`]), the last few one by one with the same formulas: the face states
//! of each cell ([`evolved_faces`]), the flux through each face ([`hllc`]), and the
//! update of each cell with its primitive state and signal speed. Every lane computes
//! what a single cell would, operation for operation, so the results do not depend on
//! the lane form, the block a cell falls in or the thread that takes it.
//!
//! Columns: the primitive states $(\rho, v, P)$ hold cell $j$ at index $j + 1$, with
//! cell $M - 1$ at index 0 and cell 0 at index $M + 1$ (the periodic ghosts); the lower
//! face states hold cell $j$ at $j$, the upper ones at $j + 1$ (cell $M - 1$'s also at 0);
//! the fluxes hold face $j - \tfrac12$ at $j$, and face $M - \tfrac12$ also at $M$.

use rayon::prelude::*;

use super::flux::{evolved_faces, hllc, Gas, State};
use crate::lanes::{LaneForm, Lanewise, Real, Wide, LANES};

/// Cells per block of a parallel pass (a multiple of [`LANES`]).
pub const BLOCK: usize = 1024;

/// Three columns of one kind: $(\rho, v, P)$, $(\rho, \rho v, E)$ or their fluxes.
pub type Columns = [Vec<f64>; 3];

/// The three numbers at index `at` of `columns`, on lanes `at .. at + 8` for a wide `R`.
#[inline(always)]
fn load3<R: Real>(columns: [&[f64]; 3], at: usize) -> [R; 3] {
    [
        R::load_from(columns[0], at),
        R::load_from(columns[1], at),
        R::load_from(columns[2], at),
    ]
}

/// The primitive state at index `at` of `columns` ([`load3`]).
#[inline(always)]
fn load<R: Real>(columns: [&[f64]; 3], at: usize) -> State<R> {
    let [density, velocity, pressure] = load3(columns, at);
    State {
        density,
        velocity,
        pressure,
    }
}

/// Writes `values` at index `at` of `columns`.
#[inline(always)]
fn store<R: Real>(values: [R; 3], columns: &mut [&mut [f64]; 3], at: usize) {
    values[0].store_to(columns[0], at);
    values[1].store_to(columns[1], at);
    values[2].store_to(columns[2], at);
}

#[inline(always)]
fn components<R>(state: State<R>) -> [R; 3] {
    [state.density, state.velocity, state.pressure]
}

fn view(columns: &Columns) -> [&[f64]; 3] {
    [&columns[0], &columns[1], &columns[2]]
}

/// The blocks of `range` of the three columns, for a parallel pass.
fn blocks(
    columns: &mut Columns,
    range: std::ops::Range<usize>,
) -> impl IndexedParallelIterator<Item = [&mut [f64]; 3]> {
    let [a, b, c] = columns;
    a[range.clone()]
        .par_chunks_mut(BLOCK)
        .zip(b[range.clone()].par_chunks_mut(BLOCK))
        .zip(c[range].par_chunks_mut(BLOCK))
        .map(|((a, b), c)| [a, b, c])
}

/// Copies index `from` of each column to index `to`.
fn copy(columns: &mut Columns, from: usize, to: usize) {
    for column in columns.iter_mut() {
        column[to] = column[from];
    }
}

/// The start of each chunk of eight cells of a block of `len`, and of each cell after
/// the last whole chunk.
#[inline(always)]
fn chunks(
    len: usize,
) -> (
    std::iter::StepBy<std::ops::Range<usize>>,
    std::ops::Range<usize>,
) {
    let whole = len - len % LANES;
    ((0..whole).step_by(LANES), whole..len)
}

/// Sets the face states `lower` and `upper` of every cell from the primitive states.
pub fn faces(
    lanes: LaneForm,
    primitive: &Columns,
    (lower, upper): (&mut Columns, &mut Columns),
    ratio: f64,
    gamma: f64,
) {
    let cells = lower[0].len();
    blocks(lower, 0..cells)
        .zip(blocks(upper, 1..cells + 1))
        .enumerate()
        .for_each(|(block, (lower, upper))| {
            lanes.run(Faces {
                primitive: view(primitive),
                first: block * BLOCK,
                lower,
                upper,
                ratio,
                gamma,
            })
        });
    copy(upper, cells, 0);
}

/// [`faces`] of one block.
struct Faces<'a> {
    primitive: [&'a [f64]; 3],
    first: usize,
    lower: [&'a mut [f64]; 3],
    upper: [&'a mut [f64]; 3],
    ratio: f64,
    gamma: f64,
}

impl Faces<'_> {
    /// The faces of the cells `first + k ..` (one, or eight for a wide `R`).
    #[inline(always)]
    fn at<R: Real>(&mut self, k: usize) {
        let j = self.first + k;
        let (before, here, after) = (
            load::<R>(self.primitive, j),
            load::<R>(self.primitive, j + 1),
            load::<R>(self.primitive, j + 2),
        );
        let gas = Gas::of(self.gamma);
        let (lower, upper) = evolved_faces(before, here, after, R::splat(self.ratio), gas);
        store(components(lower), &mut self.lower, k);
        store(components(upper), &mut self.upper, k);
    }
}

impl Lanewise for Faces<'_> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(mut self) {
        let len = self.lower[0].len();
        let (wide, single) = chunks(len);
        for k in wide {
            self.at::<W>(k);
        }
        for k in single {
            self.at::<f64>(k);
        }
    }
}

/// Sets the flux through every face from the face states.
pub fn fluxes(
    lanes: LaneForm,
    (lower, upper): (&Columns, &Columns),
    flux: &mut Columns,
    gamma: f64,
) {
    let cells = lower[0].len();
    blocks(flux, 0..cells)
        .enumerate()
        .for_each(|(block, flux)| {
            lanes.run(Fluxes {
                lower: view(lower),
                upper: view(upper),
                first: block * BLOCK,
                flux,
                gamma,
            })
        });
    copy(flux, 0, cells);
}

/// [`fluxes`] of one block.
struct Fluxes<'a> {
    lower: [&'a [f64]; 3],
    upper: [&'a [f64]; 3],
    first: usize,
    flux: [&'a mut [f64]; 3],
    gamma: f64,
}

impl Fluxes<'_> {
    /// The fluxes through the faces `first + k ..`: between the upper face of the cell
    /// before and the lower face of the cell.
    #[inline(always)]
    fn at<R: Real>(&mut self, k: usize) {
        let j = self.first + k;
        let flux = hllc(
            load::<R>(self.upper, j),
            load::<R>(self.lower, j),
            Gas::of(self.gamma),
        );
        store(flux, &mut self.flux, k);
    }
}

impl Lanewise for Fluxes<'_> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(mut self) {
        let len = self.flux[0].len();
        let (wide, single) = chunks(len);
        for k in wide {
            self.at::<W>(k);
        }
        for k in single {
            self.at::<f64>(k);
        }
    }
}

/// Updates every cell's conserved state by its fluxes times `ratio` $= \Delta t/\Delta
/// x$ and sets its primitive state; returns the largest signal speed $|v| + c$, or the
/// first cell whose state is not physical.
pub fn update(
    lanes: LaneForm,
    flux: &Columns,
    (conserved, primitive): (&mut Columns, &mut Columns),
    ratio: f64,
    gamma: f64,
) -> Result<f64, usize> {
    let cells = conserved[0].len();
    let found: Vec<Result<f64, usize>> = blocks(conserved, 0..cells)
        .zip(blocks(primitive, 1..cells + 1))
        .enumerate()
        .map(|(block, (conserved, primitive))| {
            lanes.run(Update {
                flux: view(flux),
                first: block * BLOCK,
                conserved,
                primitive,
                ratio,
                gamma,
            })
        })
        .collect();
    let mut speed: f64 = 0.0;
    for block in found {
        speed = speed.max(block?);
    }
    copy(primitive, cells, 0);
    copy(primitive, 1, cells + 1);
    Ok(speed)
}

/// [`update`] of one block.
struct Update<'a> {
    flux: [&'a [f64]; 3],
    first: usize,
    conserved: [&'a mut [f64]; 3],
    primitive: [&'a mut [f64]; 3],
    ratio: f64,
    gamma: f64,
}

impl Update<'_> {
    /// Updates the cells `first + k ..`; returns their signal speeds and where they are
    /// physical.
    #[inline(always)]
    fn at<R: Real>(&mut self, k: usize) -> (R, R::Mask) {
        let j = self.first + k;
        let ratio = R::splat(self.ratio);
        let flux = self.flux;
        let (lower, upper) = (load3::<R>(flux, j), load3::<R>(flux, j + 1));
        let old = load3::<R>(
            [
                &*self.conserved[0],
                &*self.conserved[1],
                &*self.conserved[2],
            ],
            k,
        );
        let state = [
            old[0] - ratio * (upper[0] - lower[0]),
            old[1] - ratio * (upper[1] - lower[1]),
            old[2] - ratio * (upper[2] - lower[2]),
        ];
        store(state, &mut self.conserved, k);
        let gas = Gas::of(self.gamma);
        let primitive = State::of(state, gas.adiabatic);
        store(components(primitive), &mut self.primitive, k);
        let speed = primitive.velocity.abs() + primitive.sound_speed(gas.gamma);
        (speed, primitive.physical())
    }
}

impl Lanewise for Update<'_> {
    type Output = Result<f64, usize>;
    #[inline(always)]
    fn run<W: Wide>(mut self) -> Result<f64, usize> {
        let len = self.conserved[0].len();
        let first = self.first;
        let (wide, single) = chunks(len);
        let mut fastest = W::splat(0.0);
        for k in wide {
            let (speed, physical) = self.at::<W>(k);
            if !W::all(physical) {
                let lane = (!W::bits(physical)).trailing_zeros() as usize;
                return Err(first + k + lane);
            }
            fastest = fastest.max(speed);
        }
        let mut lanes = [0.0; LANES];
        fastest.store(&mut lanes);
        let mut speed = lanes.into_iter().fold(0.0, f64::max);
        for k in single {
            let (single, physical) = self.at::<f64>(k);
            if !physical {
                return Err(first + k);
            }
            speed = speed.max(single);
        }
        Ok(speed)
    }
}
