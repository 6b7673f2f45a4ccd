//! Every scene key that a scene file or `--set KEY=VALUE` takes, with its type, default,
//! valid range and meaning.
//!
//! [`KEYS`] is the one list: `sph1d keys` prints it as [`text`], `sph1d keys --markdown`
//! as the table of README.md's "Scene keys" section ([`markdown`]), and tests hold the
//! README table to that output and each key and default to the scene's serde schema
//! ([`crate::scene::Scene`]), so the three cannot drift apart.

/// One scene key. The texts are Markdown, as in README.md (backquotes, `\|` for a bar).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The dotted key, `sph.kernel`.
    pub key: &'static str,
    /// Its TOML type: `float`, `integer`, `string`, `boolean` or `[float, float]`.
    pub kind: &'static str,
    /// Its default as TOML, or `required`, `none`, or `form` (a key of one form of
    /// initial state, [`crate::scene::Profile`]).
    pub default: &'static str,
    /// The values it may take (empty: any of its type).
    pub range: &'static str,
    /// What it sets.
    pub meaning: &'static str,
}

/// Every scene key, in the order of README.md's table.
pub const KEYS: &[Key] = &[
    Key {
        key: "name",
        kind: "string",
        default: "required",
        range: "letters, digits, `-`, `_`, `.`, not only dots; at most 255 bytes",
        meaning: "default output folder `output/NAME`",
    },
    Key {
        key: "length",
        kind: "float",
        default: "required",
        range: "> 0",
        meaning: "length L of the periodic domain [0, L)",
    },
    Key {
        key: "interface",
        kind: "float",
        default: "form",
        range: "0 < x₀ < `length`",
        meaning: "two states: position x₀ of the interface",
    },
    Key {
        key: "particles",
        kind: "integer",
        default: "form",
        range: "≥ 2k + 1 (neighbour mode), < 2³²",
        meaning: "particle count N (the file's with `initial`)",
    },
    Key {
        key: "placement",
        kind: "string",
        default: "`\"equal-mass\"`",
        range: "`\"equal-mass\"`, `\"equal-spacing\"`",
        meaning: "equal masses, or spacing L/N with masses ρΔx",
    },
    Key {
        key: "interface_phase",
        kind: "float",
        default: "`0.0`",
        range: "[0, 1)",
        meaning: "fraction of a cell before the first interface",
    },
    Key {
        key: "interface_width",
        kind: "float",
        default: "`0.0`",
        range: "0, or [10⁻⁶, min(x₀, L − x₀)/(2Δx_L)]",
        meaning: "jumps smoothed over ± this many left spacings Δx_L ([docs/scenes.md](docs/scenes.md))",
    },
    Key {
        key: "gamma",
        kind: "float",
        default: "`1.4`",
        range: "> 1",
        meaning: "adiabatic index γ",
    },
    Key {
        key: "t_end",
        kind: "float",
        default: "required",
        range: "> 0",
        meaning: "end time",
    },
    Key {
        key: "snapshot_every",
        kind: "float",
        default: "required",
        range: "> 0, ≥ `t_end`/10⁵",
        meaning: "interval between snapshots",
    },
    Key {
        key: "l1_window",
        kind: "[float, float]",
        default: "none",
        range: "exactly two numbers, A < B, overlapping (0, `length`)",
        meaning: "L1 norms over A < x < B only",
    },
    Key {
        key: "max_steps",
        kind: "integer",
        default: "`10000000`",
        range: "≥ 1",
        meaning: "stop at this many steps if `t_end` is not reached (exit 1)",
    },
    Key {
        key: "time_step_floor",
        kind: "float",
        default: "`1e-9`",
        range: "[0, 1)",
        meaning: "stop as unstable when Δt < this × `t_end` (0: off)",
    },
    Key {
        key: "left.density",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "ρ on the left",
    },
    Key {
        key: "left.velocity",
        kind: "float",
        default: "form",
        range: "finite",
        meaning: "v on the left",
    },
    Key {
        key: "left.pressure",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "P on the left",
    },
    Key {
        key: "right.density",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "ρ on the right",
    },
    Key {
        key: "right.velocity",
        kind: "float",
        default: "form",
        range: "finite",
        meaning: "v on the right",
    },
    Key {
        key: "right.pressure",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "P on the right",
    },
    Key {
        key: "region.from",
        kind: "float",
        default: "form",
        range: "0, then the previous `to`",
        meaning: "`[[region]]`: start of a uniform region (`--set region.N.from`, N from 1)",
    },
    Key {
        key: "region.to",
        kind: "float",
        default: "form",
        range: "> `from`; `length` for the last",
        meaning: "its end",
    },
    Key {
        key: "region.density",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "its ρ",
    },
    Key {
        key: "region.velocity",
        kind: "float",
        default: "form",
        range: "finite",
        meaning: "its v",
    },
    Key {
        key: "region.pressure",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "its P",
    },
    Key {
        key: "wave.density",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "sound wave: background ρ₀",
    },
    Key {
        key: "wave.pressure",
        kind: "float",
        default: "form",
        range: "> 0",
        meaning: "background P₀",
    },
    Key {
        key: "wave.velocity",
        kind: "float",
        default: "`0.0`",
        range: "finite",
        meaning: "background v₀",
    },
    Key {
        key: "wave.amplitude",
        kind: "float",
        default: "form",
        range: "(0, 1)",
        meaning: "A of ρ = ρ₀(1 + A sin kx)",
    },
    Key {
        key: "wave.wavelengths",
        kind: "integer",
        default: "`1`",
        range: "[1, N/8]",
        meaning: "n of k = 2πn/L",
    },
    Key {
        key: "initial",
        kind: "string",
        default: "form",
        range: "an NPY file",
        meaning: "a snapshot or numpy record, relative to the scene file ([docs/scenes.md](docs/scenes.md))",
    },
    Key {
        key: "sph.kernel",
        kind: "string",
        default: "`\"cubic-spline\"`",
        range: "`\"cubic-spline\"`, `\"quintic-spline\"`, `\"wendland-c2\"`, `\"wendland-c4\"`",
        meaning: "smoothing kernel",
    },
    Key {
        key: "sph.neighbors",
        kind: "integer",
        default: "`64`",
        range: "≥ 2",
        meaning: "k: 2h reaches the k-th nearest particle (neighbour mode)",
    },
    Key {
        key: "sph.finder",
        kind: "string",
        default: "`\"grid\"`",
        range: "`\"grid\"`, `\"sort\"`",
        meaning: "neighbour finder (`sort`: O(N² log N))",
    },
    Key {
        key: "sph.alpha",
        kind: "float",
        default: "`1.0`",
        range: "≥ 0",
        meaning: "Monaghan viscosity α",
    },
    Key {
        key: "sph.beta",
        kind: "float",
        default: "`2.0`",
        range: "≥ 0",
        meaning: "Monaghan viscosity β",
    },
    Key {
        key: "sph.epsilon",
        kind: "float",
        default: "`0.01`",
        range: "> 0",
        meaning: "softening ε in μᵢⱼ",
    },
    Key {
        key: "sph.cfl",
        kind: "float",
        default: "`0.3`",
        range: "(0, 1]",
        meaning: "Courant number C of Δt = C h/vˢⁱᵍ",
    },
    Key {
        key: "sph.viscosity",
        kind: "string",
        default: "`\"constant\"`",
        range: "`\"constant\"`, `\"morris-monaghan\"`, `\"cullen-dehnen\"`",
        meaning: "constant α, or a per-particle switch",
    },
    Key {
        key: "sph.alpha_min",
        kind: "float",
        default: "`0.1`",
        range: "≥ 0, ≤ `sph.alpha_max`",
        meaning: "the switch's floor of α",
    },
    Key {
        key: "sph.alpha_max",
        kind: "float",
        default: "`1.0`",
        range: "> 0",
        meaning: "the switch's ceiling of α",
    },
    Key {
        key: "sph.alpha_decay",
        kind: "float",
        default: "`0.1`",
        range: "> 0",
        meaning: "ℓ of the decay time τ = h/(ℓc)",
    },
    Key {
        key: "sph.conductivity",
        kind: "boolean",
        default: "`false`",
        range: "",
        meaning: "Price (2008) artificial conductivity",
    },
    Key {
        key: "sph.alpha_u",
        kind: "float",
        default: "`1.0`",
        range: "≥ 0",
        meaning: "conductivity coefficient α_u",
    },
    Key {
        key: "sph.conductivity_signal",
        kind: "string",
        default: "`\"pressure\"`",
        range: "`\"pressure\"`, `\"velocity\"`",
        meaning: "conductivity signal: √(\\|ΔP\\|/ρ̄) or approach speed",
    },
    Key {
        key: "sph.energy_cfl",
        kind: "float",
        default: "`0.0`",
        range: "[0, 1]",
        meaning: "C_u of Δt ≤ C_u u/\\|du/dt\\| (0: off)",
    },
    Key {
        key: "sph.force_cfl",
        kind: "float",
        default: "`0.0`",
        range: "[0, 1]",
        meaning: "C_a of Δt ≤ C_a √(h/\\|a\\|) (0: off)",
    },
    Key {
        key: "sph.smoothing",
        kind: "string",
        default: "`\"neighbors\"`",
        range: "`\"neighbors\"`, `\"density\"`",
        meaning: "h from k, or h = η m/ρ with grad-h terms",
    },
    Key {
        key: "sph.eta",
        kind: "float",
        default: "`1.2`",
        range: "[0.9, 16]",
        meaning: "η of h = η m/ρ (density smoothing)",
    },
    Key {
        key: "sph.smoothing_tolerance",
        kind: "float",
        default: "`1e-10`",
        range: "[1e-14, 1e-4]",
        meaning: "residual of the h solve (density smoothing)",
    },
    Key {
        key: "sph.reconstruction",
        kind: "string",
        default: "`\"none\"`",
        range: "`\"none\"`, `\"van-leer\"`, `\"minmod\"`",
        meaning: "viscosity on limited midpoint velocities",
    },
    Key {
        key: "sph.reconstruction_eta_crit",
        kind: "float",
        default: "`0.0`",
        range: "≥ 0",
        meaning: "Rosswog's η_c fade-out of the reconstruction (0: off)",
    },
    Key {
        key: "sph.reconstruction_eta_fold",
        kind: "float",
        default: "`0.2`",
        range: "> 0",
        meaning: "width η_f of that fade",
    },
];

/// The header of the Markdown table.
const MARKDOWN_HEADER: &str =
    "| key | type | default | valid range | meaning |\n|---|---|---|---|---|\n";

/// A name that is neither a scene key nor a table of keys.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{0}` is not a scene key or table{hint} (sph1d keys lists them)",
    hint = super::schema::hint(.0)
)]
pub struct UnknownKey(pub String);

/// The keys `selection` names (a key, or a table's keys), in table order; all of them
/// for an empty selection. A name that is neither is refused.
pub fn select(selection: &[String]) -> Result<Vec<Key>, UnknownKey> {
    if selection.is_empty() {
        return Ok(KEYS.to_vec());
    }
    let named = |key: &Key, name: &str| {
        key.key == name
            || key
                .key
                .strip_prefix(name)
                .is_some_and(|rest| rest.starts_with('.'))
    };
    if let Some(unknown) = selection
        .iter()
        .find(|name| !KEYS.iter().any(|key| named(key, name)))
    {
        return Err(UnknownKey(unknown.clone()));
    }
    Ok(KEYS
        .iter()
        .filter(|key| selection.iter().any(|name| named(key, name)))
        .copied()
        .collect())
}

/// The rows of `keys` as README.md's Markdown table, header included.
pub fn markdown(keys: &[Key]) -> String {
    let mut text = MARKDOWN_HEADER.to_string();
    for key in keys {
        let key_cell = format!("`{}`", key.key);
        text.push('|');
        for cell in [
            key_cell.as_str(),
            key.kind,
            key.default,
            key.range,
            key.meaning,
        ] {
            match cell.is_empty() {
                true => text.push_str(" |"),
                false => text.push_str(&format!(" {cell} |")),
            }
        }
        text.push('\n');
    }
    text
}

/// Markdown cell text as plain text: no backquotes, `\|` as `|`, a link as its text.
pub fn plain(markdown: &str) -> String {
    let mut text = markdown.replace('`', "").replace("\\|", "|");
    // `[label](target)` -> `label`.
    while let Some(start) = text.find("](") {
        let Some(open) = text[..start].rfind('[') else {
            break;
        };
        let Some(close) = text[start..].find(')') else {
            break;
        };
        let label = text[open + 1..start].to_string();
        text.replace_range(open..start + close + 1, &label);
    }
    text
}

/// `keys` as text: per key, a line with its name, type and default, then its meaning
/// and its valid range, indented.
pub fn text(keys: &[Key]) -> String {
    let mut text = String::new();
    for key in keys {
        let default = match key.default {
            "required" => "required".to_string(),
            "none" => "default none".to_string(),
            "form" => "with its form of initial state".to_string(),
            value => format!("default {}", plain(value)),
        };
        text.push_str(&format!("{} ({}, {default})\n", key.key, key.kind));
        text.push_str(&format!("    {}\n", plain(key.meaning)));
        if !key.range.is_empty() {
            text.push_str(&format!("    valid: {}\n", plain(key.range)));
        }
    }
    text
}

#[cfg(test)]
mod tests;
