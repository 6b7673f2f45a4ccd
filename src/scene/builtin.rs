//! The built-in scenes: the TOML files of `data/scenes/`, compiled into the binary and
//! chosen by name ([`super::Scene::load`]).

/// Built-in scenes, by name, with their TOML text.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("sod", include_str!("../../data/scenes/sod.toml")),
    (
        "sod-matched",
        include_str!("../../data/scenes/sod-matched.toml"),
    ),
    ("toro1", include_str!("../../data/scenes/toro1.toml")),
    ("toro2", include_str!("../../data/scenes/toro2.toml")),
    ("toro3", include_str!("../../data/scenes/toro3.toml")),
    ("toro4", include_str!("../../data/scenes/toro4.toml")),
    ("toro5", include_str!("../../data/scenes/toro5.toml")),
    (
        "ratio-1e5",
        include_str!("../../data/scenes/ratio-1e5.toml"),
    ),
    (
        "sound-wave",
        include_str!("../../data/scenes/sound-wave.toml"),
    ),
    (
        "blast-waves",
        include_str!("../../data/scenes/blast-waves.toml"),
    ),
];

pub(super) fn built_in_names() -> String {
    BUILT_IN
        .iter()
        .map(|(name, _)| *name)
        .collect::<Vec<_>>()
        .join(", ")
}
