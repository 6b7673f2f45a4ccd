//! `sph1d reference SCENE`: the scene's Euler problem solved on a fine grid of cells
//! by the second-order finite-volume scheme of [`crate::finite_volume`], written as a
//! snapshot-format NPY file that numpy loads and `compare --reference` takes.
//!
//! The solve runs to the scene's `t_end` (or `--time`) on $M$ cells (`--cells`, even),
//! then again on $M/2$; the L1 distance between the fine solve, averaged pairwise onto
//! the coarse cells, and the coarse one is printed as the reference's own error
//! estimate, over the scene's `l1_window` (the whole tube without one). For a scheme of
//! order $p$ the fine solve's error is about $1/(2^p - 1)$ of that distance: the
//! distance itself at the first order of shocks and contacts, a third of it where the
//! flow is smooth.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::output::{Format, Output, Request};
use super::values::{self, whole};
use super::{BadInput, WriteFailure};
use crate::finite_volume::{l1_distance, FiniteVolume, FiniteVolumeError};
use crate::snapshot::{self, SnapshotMeta};

/// Options of `sph1d reference`.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(value_name = "SCENE", value_parser = values::SceneName)]
    pub scene: String,
    /// Number M of cells, even: the error estimate solves on M/2.
    #[arg(long, default_value_t = 20000, allow_negative_numbers = true,
          value_parser = whole::<u32>(8, u32::MAX as u64))]
    pub cells: u32,
    /// Time to solve to [default: the scene's t_end].
    #[arg(long, allow_negative_numbers = true, value_parser = values::non_negative)]
    pub time: Option<f64>,
    /// Output file (`-`: standard output) [default: output/SCENE-NAME/reference_tT.npy].
    #[arg(short, long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write a name a run folder owns, or into a folder a running sph1d has locked.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `sph1d reference`.
pub fn reference(args: &ReferenceArgs) -> anyhow::Result<()> {
    let scene = super::load_scene(&args.scene)?;
    let cells = args.cells as usize;
    if !cells.is_multiple_of(2) {
        return Err(BadInput(format!(
            "--cells {cells}: must be even (the error estimate solves on half the cells)"
        ))
        .into());
    }
    crate::run::memory::check(cells, crate::run::memory::available_bytes())
        .with_context(|| format!("--cells {cells}"))?;
    let time = args.time.unwrap_or(scene.t_end);
    let shown = crate::Shortest(time);
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("output")
            .join(&scene.name)
            .join(format!("reference_t{shown}.npy"))
    });
    // Refused before the solve, not after it.
    let inputs: Vec<&Path> = super::scene_file(&args.scene).into_iter().collect();
    let output = Output::check(Request {
        path: &out,
        format: Format::Npy,
        inputs: &inputs,
        product: None,
        overwrite: args.overwrite,
    })?;
    let solve = |cells: usize| -> anyhow::Result<FiniteVolume> {
        let mut solve = FiniteVolume::new(&scene, cells).map_err(refusal)?;
        solve.advance_to(time).with_context(|| {
            format!(
                "the finite-volume solve of scene `{}` on {cells} cells failed",
                scene.name
            )
        })?;
        Ok(solve)
    };
    let started = Instant::now();
    let fine = solve(cells)?;
    let seconds = started.elapsed().as_secs_f64();
    let coarse = solve(cells / 2)?;
    if let Output::File(out) = &output {
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| WriteFailure::new(dir, e))?;
        }
    }
    let meta = SnapshotMeta {
        time,
        step: fine.steps,
        gamma: scene.gamma,
        length: scene.length,
        scene: scene.to_toml(),
    };
    output.write(|out| {
        snapshot::write(out, &meta, &fine.profile()).map_err(|e| WriteFailure::new(out, e))?;
        Ok(())
    })?;
    // Standard output that holds the file takes no lines after it: they go to stderr.
    let to_stdout = matches!(output, Output::Stream { descriptor: 1, .. });
    let tell = |line: String| match to_stdout {
        true => crate::note!("{line}"),
        false => crate::say!("{line}"),
    };
    tell(format!(
        "{}: finite-volume solution at t = {shown} on {cells} cells, {} in {seconds:.2} s",
        scene.name,
        crate::counted(fine.steps, "step")
    ));
    let window = scene.l1_window.map(|[a, b]| (a, b));
    let halved = fine.halved().unwrap_or_default();
    if let Some([rho, v, p, u]) = l1_distance(
        &halved,
        &coarse.primitives(),
        scene.length,
        scene.gamma,
        window,
    ) {
        let over = match window {
            Some((a, b)) => format!("over {a} < x < {b}"),
            None => "over the tube".to_string(),
        };
        tell(format!(
            "  error estimate, L1 to the solve on {} cells {over}: \
             rho {rho:.3e}, v {v:.3e}, P {p:.3e}, u {u:.3e}",
            cells / 2
        ));
    }
    let (start, end) = (FiniteVolume::new(&scene, cells).map_err(refusal)?, &fine);
    let [mass, momentum, energy] = start.totals();
    let [mass_end, momentum_end, energy_end] = end.totals();
    tell(format!(
        "  conservation: dM/M = {:.1e}, dp = {:.1e}, dE/E = {:.1e}",
        (mass_end - mass) / mass,
        momentum_end - momentum,
        (energy_end - energy) / energy
    ));
    crate::note!("wrote {}", output.shown().display());
    Ok(())
}

/// A solve that cannot start, as bad input (exit 2).
fn refusal(error: FiniteVolumeError) -> anyhow::Error {
    match error {
        FiniteVolumeError::Initial(initial) => initial.into(),
        other => BadInput(other.to_string()).into(),
    }
}
