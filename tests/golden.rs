//! The proof of bit-identity: a fixed set of runs, every field of every snapshot they
//! write, against digests stored in `tests/golden/digests.txt`.
//!
//! The set covers each traversal and option the engine picks between: the seed (grid
//! finder, k = 64), the seed with the sort finder, k = 8 and k = 3 (few neighbours),
//! `sod-matched` (a particle on the interface), `sod-matched` with density smoothing
//! (h = eta m/rho with grad-h terms), Toro's tests 1-5 (strong shocks, near-vacuum,
//! particle crossings), the Morris-Monaghan and Cullen-Dehnen switches, conductivity,
//! reconstructed viscosity, and the other kernels. Runs are cut short and made smaller
//! where the full scene would take long (the sort finder is $O(N^2 \log N)$ per step);
//! most still take hundreds of steps. The whole set takes about 20 s.
//!
//! A failure lists the snapshot fields whose digest changed. A change of the loops'
//! arithmetic that is meant (a different order of a sum) is checked against the old
//! digests' run to agree at round-off, then the digests are regenerated with
//!
//! ```sh
//! SPH1D_BLESS=1 cargo test --release --test integration golden
//! ```
//!
//! and the commit says why. The digests are independent of the thread count and of the
//! lane type the build picks (native or portable), which the tests check elsewhere.

use std::fmt::Write as _;
use std::path::Path;

use sph1d::fnv::fnv1a;
use sph1d::particles::Particles;
use sph1d::run::{run, RunOptions};
use sph1d::scene::Scene;
use sph1d::snapshot;

/// Where the digests live, from the crate root.
const DIGESTS: &str = "tests/golden/digests.txt";

/// One golden run: a label, a built-in scene and the overrides applied to it.
struct Case {
    label: &'static str,
    scene: &'static str,
    overrides: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        label: "seed",
        scene: "sod",
        overrides: &[],
    },
    Case {
        label: "seed-sort",
        scene: "sod",
        overrides: &[
            "t_end=0.02",
            "snapshot_every=0.01",
            "sph.finder=sort",
            "particles=600",
        ],
    },
    Case {
        label: "k8",
        scene: "sod",
        overrides: &["sph.neighbors=8", "t_end=0.05", "snapshot_every=0.025"],
    },
    Case {
        label: "k3",
        scene: "sod",
        overrides: &["sph.neighbors=3", "t_end=0.02", "snapshot_every=0.01"],
    },
    Case {
        label: "sod-matched",
        scene: "sod-matched",
        overrides: &["t_end=0.04", "snapshot_every=0.02"],
    },
    Case {
        label: "density-smoothing",
        scene: "sod-matched",
        overrides: &[
            "sph.smoothing=density",
            "sph.eta=1.0",
            "sph.alpha=0.25",
            "sph.beta=2",
            "t_end=0.04",
            "snapshot_every=0.02",
        ],
    },
    Case {
        label: "toro1",
        scene: "toro1",
        overrides: &["particles=2640", "t_end=0.1", "snapshot_every=0.05"],
    },
    Case {
        label: "toro2",
        scene: "toro2",
        overrides: &["particles=1920", "t_end=0.06", "snapshot_every=0.03"],
    },
    Case {
        label: "toro3",
        scene: "toro3",
        overrides: &["particles=1700", "t_end=0.006", "snapshot_every=0.003"],
    },
    Case {
        label: "toro4",
        scene: "toro4",
        overrides: &["particles=2000", "t_end=0.0175", "snapshot_every=0.00875"],
    },
    Case {
        label: "toro5",
        scene: "toro5",
        overrides: &["particles=2000", "t_end=0.0175", "snapshot_every=0.00875"],
    },
    Case {
        label: "morris-monaghan",
        scene: "sod",
        overrides: &[
            "sph.viscosity=morris-monaghan",
            "t_end=0.05",
            "snapshot_every=0.025",
        ],
    },
    Case {
        label: "cullen-dehnen",
        scene: "sod",
        overrides: &[
            "sph.viscosity=cullen-dehnen",
            "t_end=0.05",
            "snapshot_every=0.025",
        ],
    },
    Case {
        label: "conductivity",
        scene: "sod",
        overrides: &[
            "sph.conductivity=true",
            "t_end=0.05",
            "snapshot_every=0.025",
        ],
    },
    Case {
        label: "reconstruction",
        scene: "sod",
        overrides: &[
            "sph.reconstruction=van-leer",
            "t_end=0.05",
            "snapshot_every=0.025",
        ],
    },
    Case {
        label: "wendland-c4",
        scene: "sod",
        overrides: &[
            "sph.kernel=wendland-c4",
            "t_end=0.02",
            "snapshot_every=0.02",
        ],
    },
    Case {
        label: "quintic-k16",
        scene: "sod",
        overrides: &[
            "sph.kernel=quintic-spline",
            "sph.neighbors=16",
            "t_end=0.02",
            "snapshot_every=0.02",
        ],
    },
];

/// The digest lines of one snapshot: `label file field digest`, one per field.
fn digest_lines(label: &str, file: &str, path: &Path, out: &mut String) {
    let snap = snapshot::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let meta = &snap.meta;
    let p: &Particles = &snap.particles;
    let mut line = |field: &str, bytes: &[u8]| {
        writeln!(out, "{label} {file} {field} {:016x}", fnv1a(bytes)).unwrap();
    };
    line("time", &meta.time.to_le_bytes());
    line("step", &meta.step.to_le_bytes());
    for (name, field) in Particles::FLOAT_FIELD_NAMES.iter().zip(p.float_fields()) {
        line(name, bytemuck::cast_slice(field));
    }
    line("id", bytemuck::cast_slice(&p.id));
    line("neighbors", bytemuck::cast_slice(&p.interacting_pairs));
    if !p.viscosity_alpha.is_empty() {
        line("alpha", bytemuck::cast_slice(&p.viscosity_alpha));
    }
}

/// Runs every case and returns the digest lines of all their snapshots.
fn digests() -> String {
    let mut out = String::new();
    for case in CASES {
        let scene = Scene::load(case.scene)
            .and_then(|s| s.with_overrides(case.overrides))
            .unwrap_or_else(|e| panic!("{}: {e}", case.label));
        let dir = tempfile::tempdir().unwrap();
        run(&scene, dir.path(), &RunOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", case.label));
        let mut files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|name| name.starts_with("snapshot_") && name.ends_with(".npy"))
            .collect();
        files.sort();
        assert!(files.len() >= 2, "{}: {files:?}", case.label);
        for file in &files {
            digest_lines(case.label, file, &dir.path().join(file), &mut out);
        }
    }
    out
}

#[test]
fn every_snapshot_field_matches_its_stored_digest() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(DIGESTS);
    let now = digests();
    if std::env::var_os("SPH1D_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &now).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let stored = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (SPH1D_BLESS=1 writes it)", path.display()));
    let changed: Vec<String> = now
        .lines()
        .zip(stored.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("now {a}\n was {b}"))
        .collect();
    assert_eq!(
        now.lines().count(),
        stored.lines().count(),
        "the golden set changed size: regenerate the digests on purpose"
    );
    assert!(
        changed.is_empty(),
        "{} of {} snapshot fields changed:\n{}",
        changed.len(),
        now.lines().count(),
        changed.join("\n")
    );
}

#[test]
fn a_changed_field_changes_its_digest() {
    // The check can fail: one ulp in one value of one field shows.
    let mut p = vec![0.1_f64, 0.2, 0.3];
    let before = fnv1a(bytemuck::cast_slice(&p));
    p[1] = f64::from_bits(p[1].to_bits() + 1);
    assert_ne!(before, fnv1a(bytemuck::cast_slice(&p)));
}
