//! What `--help` and the man pages say besides the options: per command, a note, worked
//! examples and the files it writes, and the exit status of every command.
//!
//! [`command`] is the clap command of [`super::Cli`] with each page's note and examples
//! as its `after_help`; [`super::generate`] renders the same [`Page`]s as the EXAMPLES,
//! FILES and EXIT STATUS sections of the man pages. A test parses every example.

/// A worked example: a command line and what it does.
#[derive(Clone, Copy, Debug)]
pub struct Example {
    /// The command line, starting with `sph1d`.
    pub command: &'static str,
    /// What it does, one sentence.
    pub what: &'static str,
}

/// What one command's help and man page say besides its options.
#[derive(Clone, Copy, Debug)]
pub struct Page {
    /// The command's words after `sph1d` (empty for `sph1d` itself).
    pub path: &'static [&'static str],
    /// A paragraph after the options (may be empty).
    pub note: &'static str,
    /// Worked examples.
    pub examples: &'static [Example],
    /// The files the command reads or writes, as (file, what it holds).
    pub files: &'static [(&'static str, &'static str)],
}

/// The exit status of every command, as (codes, meaning).
pub const EXIT_STATUS: &[(&str, &str)] = &[
    ("0", "Success."),
    (
        "1",
        "A run became unstable (the state before the failed step is in \
         last_good_step_NNNNNN.npy), or reached max_steps before t_end (the state then is \
         in last_good_step_NNNNNN.npy; run --restart it with a larger --max-steps), or \
         output could not be written.",
    ),
    (
        "2",
        "Bad input, refused before anything is written: a scene, an option, a path, a \
         folder in use or holding other output, a restart snapshot, too little memory, \
         a shard.",
    ),
    (
        "130, 143",
        "Stopped by SIGINT (Ctrl-C) or SIGTERM after the current step, run or point; \
         what was done is written (interrupted_step_NNNNNN.npy, a partial sweep.csv or \
         scaling.csv) and the command that continues is printed.",
    ),
];

/// The files of a run folder.
const RUN_FILES: &[(&str, &str)] = &[
    (
        "output/SCENE/",
        "The output folder without --out (SCENE is the scene's name).",
    ),
    (
        "DIR/snapshot_NNNN.npy",
        "The state at NNNN times snapshot_every: one NPY record, a field per column, \
         with CRC-32s.",
    ),
    (
        "DIR/conservation.csv",
        "step, time, dt, kinetic, internal, total, momentum.",
    ),
    (
        "DIR/summary.json",
        "Steps, timings, energy and momentum change, L1 norms.",
    ),
    (
        "DIR/last_good_step_NNNNNN.npy",
        "The state before the step that became unstable.",
    ),
    (
        "DIR/interrupted_step_NNNNNN.npy",
        "The state at a SIGINT or SIGTERM; run --restart continues from it.",
    ),
    (
        "DIR/.sph1d.lock",
        "Held while a command writes into DIR; a second one is refused.",
    ),
];

/// The files of a sweep folder.
const SWEEP_FILES: &[(&str, &str)] = &[
    (
        "DIR/sweep.csv",
        "One row per run: settings, step-loop wall time, L1 norms, or its error.",
    ),
    (
        "DIR/sweep.png",
        "L1(rho) against wall time, log-log, the Pareto front marked.",
    ),
    (
        "DIR/convergence.csv, DIR/convergence.png",
        "The orders p of L1 proportional to N^-p per series, with two particle counts \
         or more.",
    ),
    (
        "DIR/phase_spread.csv",
        "Mean, minimum and maximum L1 over interface_phase, when it is varied.",
    ),
    (
        "DIR/runs/NNN/",
        "Each run's folder: first and last snapshot, conservation.csv, summary.json.",
    ),
    (
        "DIR/shard.json",
        "The rows of a shard (--shard), for sweep merge.",
    ),
];

/// The scene files and built-in scenes.
const SCENE_FILES: &[(&str, &str)] = &[(
    "SCENE.toml",
    "A scene file: every key, type, default and range is listed by sph1d keys.",
)];

/// Every page, `sph1d` first.
pub const PAGES: &[Page] = &[
    Page {
        path: &[],
        note: "Without a subcommand, `sph1d [SCENE] [OPTIONS]` is `sph1d run [SCENE] \
               [OPTIONS]`; `sph1d` alone runs the seed scene `sod`. Results go to \
               standard output; progress, warnings, errors and `wrote FILE` to standard \
               error.",
        examples: &[
            Example {
                command: "sph1d",
                what: "Run the seed scene (Sod's shock tube) into output/sod/.",
            },
            Example {
                command: "sph1d toro1 --out output/toro1",
                what: "Run Toro's test 1 into output/toro1/.",
            },
            Example {
                command: "sph1d plot output/toro1",
                what: "Draw the run's last snapshot against the exact solution.",
            },
            Example {
                command: "sph1d keys sph",
                what: "List the keys of the sph table, which --set takes.",
            },
        ],
        files: &[
            RUN_FILES[0],
            RUN_FILES[1],
            RUN_FILES[2],
            RUN_FILES[3],
            RUN_FILES[4],
            RUN_FILES[5],
            RUN_FILES[6],
            SWEEP_FILES[0],
            SWEEP_FILES[1],
            (
                "DIR/scaling.csv, DIR/scaling.png",
                "The times per step of sph1d scaling.",
            ),
            SCENE_FILES[0],
        ],
    },
    Page {
        path: &["run"],
        note: "",
        examples: &[
            Example {
                command: "sph1d run sod --out output/sod",
                what: "Run the seed scene into output/sod/.",
            },
            Example {
                command: "sph1d run sod --particles 7200 --set sph.kernel=wendland-c4 -o \
                          output/sod-wc4",
                what: "Override the particle count and a scene key (sph1d keys lists them).",
            },
            Example {
                command: "sph1d run my-tube.toml --t-end 0.2 --quiet",
                what: "Run a scene file to t = 0.2 without a progress bar.",
            },
            Example {
                command: "sph1d run --restart output/sod/snapshot_0004.npy --t-end 0.2",
                what: "Continue the run from its snapshot 4 to a later end time, in its \
                       folder.",
            },
        ],
        files: RUN_FILES,
    },
    Page {
        path: &["exact"],
        note: "",
        examples: &[
            Example {
                command: "sph1d exact sod --time 0.1 -o output/sod/exact_t0.1.npy",
                what: "Write the exact solution at t = 0.1 on 1000 points as a snapshot.",
            },
            Example {
                command: "sph1d exact toro1 --time 0.2 --csv --points 500 -o toro1.csv",
                what: "Write it as CSV (x,rho,v,p,u) on 500 points.",
            },
        ],
        files: &[(
            "output/SCENE/exact_tT.npy",
            "The output without -o (exact_tT.csv with --csv).",
        )],
    },
    Page {
        path: &["reference"],
        note: "The solve's error estimate is the L1 distance to the same solve on half the \
               cells, over the scene's l1_window; `compare --reference` takes the file.",
        examples: &[
            Example {
                command: "sph1d reference blast-waves --cells 20000 -o \
                          output/blast-waves/reference.npy",
                what: "Solve the interacting blast waves on 20000 cells to t_end.",
            },
            Example {
                command: "sph1d reference toro3 --cells 4000 --time 0.01 -o toro3_ref.npy",
                what: "Solve Toro's test 3 on 4000 cells to t = 0.01.",
            },
        ],
        files: &[("output/SCENE/reference_tT.npy", "The output without -o.")],
    },
    Page {
        path: &["compare"],
        note: "",
        examples: &[
            Example {
                command: "sph1d compare output/sod/snapshot_0010.npy",
                what: "Print the L1 norms over the scene's l1_window and write \
                       snapshot_0010.l1.json.",
            },
            Example {
                command: "sph1d compare output/sod/snapshot_0010.npy --window 0.2 0.8 -o \
                          l1.json",
                what: "Over 0.2 < x < 0.8 only, into l1.json.",
            },
            Example {
                command: "sph1d compare output/sod/snapshot_0010.npy --reference \
                          output/sod-fine/snapshot_0010.npy",
                what: "Against a finer run of the scene at the same time, interpolated \
                       in x, instead of the exact solution.",
            },
        ],
        files: &[(
            "SNAPSHOT.l1.json",
            "The norms, without -o: the snapshot's name with .l1.json for .npy.",
        )],
    },
    Page {
        path: &["plot"],
        note: "",
        examples: &[
            Example {
                command: "sph1d plot output/sod/snapshot_0010.npy",
                what: "Draw rho, v, P and u against x with the exact solution into \
                       snapshot_0010.png.",
            },
            Example {
                command: "sph1d plot output/sod --all --units si",
                what: "Draw every snapshot of a run folder, in SI units.",
            },
        ],
        files: &[(
            "SNAPSHOT.png",
            "The figure, without -o: the snapshot's name with .png for .npy.",
        )],
    },
    Page {
        path: &["sweep"],
        note: "`sph1d sweep merge DIR... --out DIR` combines the shards of a sweep run \
               with --shard. Ctrl-C stops after the current run; the same command again \
               skips the runs done.",
        examples: &[
            Example {
                command: "sph1d sweep sod --particles 900,1800 --neighbors 16,32 -o \
                          output/sweep-sod",
                what: "Run the four combinations and write sweep.csv and sweep.png.",
            },
            Example {
                command: "sph1d sweep sod --particles 400,800,1600 --set \
                          sph.smoothing=density --vary sph.eta=1.0,1.2 -o output/eta-sod",
                what: "Also fit the convergence orders of each eta's series.",
            },
            Example {
                command: "sph1d sweep sod --vary sph.viscosity=constant,cullen-dehnen \
                          --shard 0/2 -o output/shard-0",
                what: "Run the first of two shards, for sph1d sweep merge.",
            },
        ],
        files: SWEEP_FILES,
    },
    Page {
        path: &["sweep", "merge"],
        note: "",
        examples: &[Example {
            command: "sph1d sweep merge output/shard-0 output/shard-1 -o output/sweep",
            what: "Combine two shards into the whole sweep's files.",
        }],
        files: &[
            SWEEP_FILES[0],
            SWEEP_FILES[1],
            SWEEP_FILES[2],
            SWEEP_FILES[3],
        ],
    },
    Page {
        path: &["scaling"],
        note: "",
        examples: &[
            Example {
                command: "sph1d scaling --particles 500,1000,2000 --steps 2 -o \
                          output/scaling",
                what: "Time both finders at three particle counts.",
            },
            Example {
                command: "sph1d scaling --finder grid --threads 1,2 --budget 30 -o \
                          output/scaling-grid",
                what: "Time the grid finder on 1 and 2 threads up to 30 s per step.",
            },
        ],
        files: &[
            (
                "DIR/scaling.csv",
                "finder, particles, neighbors, threads, seconds_per_step, \
                 search_seconds_per_step, particle_updates_per_second.",
            ),
            (
                "DIR/scaling.png",
                "Time per step and per search against N, log-log, with the fitted \
                 exponents.",
            ),
        ],
    },
    Page {
        path: &["keys"],
        note: "",
        examples: &[
            Example {
                command: "sph1d keys",
                what: "List every scene key with its type, default and valid range.",
            },
            Example {
                command: "sph1d keys sph.kernel sph.viscosity",
                what: "Only these two keys.",
            },
            Example {
                command: "sph1d keys --markdown",
                what: "The table of README.md's Scene keys section.",
            },
        ],
        files: SCENE_FILES,
    },
    Page {
        path: &["scenes"],
        note: "",
        examples: &[
            Example {
                command: "sph1d scenes",
                what: "List the built-in scenes, one line each.",
            },
            Example {
                command: "sph1d scenes --show toro1 > my-scene.toml",
                what: "Start a scene file of your own from a built-in one.",
            },
        ],
        files: SCENE_FILES,
    },
    Page {
        path: &["completions"],
        note: "",
        examples: &[
            Example {
                command:
                    "sph1d completions bash > ~/.local/share/bash-completion/completions/sph1d",
                what: "Install the bash completions for your user.",
            },
            Example {
                command: "sph1d completions zsh > ~/.zfunc/_sph1d",
                what: "The zsh completions (with ~/.zfunc on fpath).",
            },
            Example {
                command: "sph1d completions fish > ~/.config/fish/completions/sph1d.fish",
                what: "The fish completions.",
            },
        ],
        files: &[],
    },
    Page {
        path: &["man"],
        note: "",
        examples: &[
            Example {
                command: "sph1d man | man -l -",
                what: "Read the page sph1d(1) without installing it.",
            },
            Example {
                command: "sph1d man -o ~/.local/share/man/man1",
                what: "Install every page (sph1d.1, sph1d-run.1, ...) for man.",
            },
        ],
        files: &[],
    },
];

/// The page of the command at `path` (the words after `sph1d`).
pub fn page<S: AsRef<str>>(path: &[S]) -> Option<&'static Page> {
    PAGES.iter().find(|page| {
        page.path.len() == path.len() && page.path.iter().zip(path).all(|(a, b)| *a == b.as_ref())
    })
}

/// The `after_help` of a page: its note, then its examples.
pub fn after_help(page: &Page) -> String {
    let mut text = String::new();
    if !page.note.is_empty() {
        text.push_str(page.note);
        text.push_str("\n\n");
    }
    text.push_str("Examples:\n");
    for example in page.examples {
        text.push_str(&format!("  {}\n      {}\n", example.command, example.what));
    }
    text.trim_end().to_string()
}

/// `command` (the command at `path`) and its subcommands with their pages' help.
fn with_pages(mut command: clap::Command, path: &[String]) -> clap::Command {
    if let Some(page) = page(path) {
        command = command.after_help(after_help(page));
    }
    let scene_help = command
        .get_positionals()
        .find(|arg| arg.get_id() == "scene")
        .and_then(|arg| arg.get_help().map(|help| help.to_string()));
    if let Some(help) = scene_help {
        let names: Vec<&str> = crate::scene::BUILT_IN
            .iter()
            .map(|(name, _)| *name)
            .collect();
        command = command.mut_arg("scene", |arg| {
            arg.help(format!("{help} [built in: {}]", names.join(", ")))
                .hide_possible_values(true)
        });
    }
    let names: Vec<String> = command
        .get_subcommands()
        .map(|sub| sub.get_name().to_string())
        .collect();
    for name in names {
        let inner = [path, std::slice::from_ref(&name)].concat();
        command = command.mut_subcommand(&name, |sub| with_pages(sub, &inner));
    }
    command
}

/// The clap command of [`super::Cli`], each (sub)command with its page's note and
/// examples after its options.
pub fn command() -> clap::Command {
    use clap::CommandFactory as _;
    with_pages(super::Cli::command(), &[])
}
