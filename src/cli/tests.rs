use super::*;
use clap::CommandFactory;

/// A write that failed under an error naming the same path again (the atomic
/// writer's) reads "cannot write PATH: CAUSE": the path once, the OS cause once.
#[test]
fn a_write_failure_names_its_path_and_cause_once() {
    let path = std::path::Path::new("out/sweep.csv");
    let io = std::io::Error::from_raw_os_error(28);
    let inner = crate::atomic::AtomicWriteError::Write {
        path: path.to_path_buf(),
        source: io,
    };
    let error = anyhow::Error::from(WriteFailure::new(path, inner));
    let text = message(&error);
    assert_eq!(
        text,
        format!(
            "cannot write out/sweep.csv: {}",
            std::io::Error::from_raw_os_error(28)
        )
    );
}

/// A run's summary.json that cannot be written names the file and the system's
/// cause (the failure of one run of a sweep on a full disk).
#[test]
fn a_summary_that_cannot_be_written_gives_its_cause() {
    let path = std::path::Path::new("out/summary.json");
    let error = crate::run::RunError::Summary(crate::atomic::AtomicWriteError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::from_raw_os_error(28),
    });
    assert_eq!(
        crate::message_of(&error),
        format!(
            "cannot write `out/summary.json`: {}",
            std::io::Error::from_raw_os_error(28)
        )
    );
}

#[test]
fn cli_definition_is_consistent() {
    Cli::command().debug_assert();
    command().debug_assert();
}

#[test]
fn without_a_subcommand_the_arguments_are_run_s() {
    let cli = Cli::try_parse_from(["sph1d", "toro1", "--particles", "400"]).unwrap();
    assert!(cli.command.is_none());
    assert_eq!(
        (cli.run.scene.as_str(), cli.run.particles),
        ("toro1", Some(400))
    );
    let cli = Cli::try_parse_from(["sph1d"]).unwrap();
    assert_eq!((cli.run.scene.as_str(), cli.run.log_every), ("sod", 1));
    let cli = Cli::try_parse_from(["sph1d", "plot", "out"]).unwrap();
    assert!(matches!(cli.command, Some(Command::Plot(_))));
}

#[test]
fn overrides_apply_and_are_validated() {
    let cli = Cli::try_parse_from([
        "sph1d",
        "run",
        "sod",
        "--particles",
        "1000",
        "--neighbors",
        "8",
    ])
    .unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    let scene = args.scene().unwrap();
    assert_eq!((scene.particles, scene.sph.neighbors), (1000, 8));

    let cli = Cli::try_parse_from([
        "sph1d",
        "run",
        "sod-matched",
        "--set",
        "sph.smoothing=density",
        "--neighbors",
        "8",
    ])
    .unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    let err = args.scene().unwrap_err().to_string();
    assert!(
        err.contains("`sph.neighbors` = 8") && err.contains("sph.eta"),
        "{err}"
    );

    let cli = Cli::try_parse_from(["sph1d", "run", "--neighbors", "2000"]).unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    let err = args.scene().unwrap_err().to_string();
    assert!(err.contains("particles"), "{err}");

    let cli = Cli::try_parse_from([
        "sph1d",
        "run",
        "--set",
        "sph.kernel=wendland-c2",
        "--set",
        "sph.cfl=0.2",
    ])
    .unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    let scene = args.scene().unwrap();
    assert_eq!(scene.sph.kernel, crate::scene::KernelKind::WendlandC2);
    assert_eq!(scene.sph.cfl, 0.2);
    let cli = Cli::try_parse_from(["sph1d", "run", "--set", "sph.cfl=2"]).unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    assert!(args.scene().unwrap_err().to_string().contains("sph.cfl"));

    assert!(Cli::try_parse_from(["sph1d", "run", "--threads", "0"]).is_err());
    assert!(Cli::try_parse_from(["sph1d", "run", "--log-every", "0"]).is_err());
    assert!(Cli::try_parse_from(["sph1d", "run", "--finder", "octree"]).is_err());
}

#[test]
fn restart_takes_the_limits_cadence_and_output() {
    let cli = Cli::try_parse_from([
        "sph1d",
        "run",
        "--restart",
        "out/snapshot_0003.npy",
        "--t-end",
        "0.2",
        "--max-steps",
        "500",
        "--snapshot-every",
        "0.05",
        "--time-step-floor",
        "0",
        "--set",
        "l1_window=[0.2, 0.8]",
        "--threads",
        "1",
    ])
    .unwrap();
    let Some(Command::Run(args)) = cli.command else {
        panic!("not a run")
    };
    assert_eq!(
        (args.t_end, args.max_steps, args.snapshot_every),
        (Some(0.2), Some(500), Some(0.05))
    );
    for conflicting in [
        &["sod"][..],
        &["--particles", "100"],
        &["--neighbors", "8"],
        &["--finder", "sort"],
    ] {
        let mut argv = vec!["sph1d", "run", "--restart", "s.npy"];
        argv.extend_from_slice(conflicting);
        let err = Cli::try_parse_from(&argv).unwrap_err().to_string();
        assert!(
            err.contains("cannot be used with"),
            "{conflicting:?}: {err}"
        );
    }
}
