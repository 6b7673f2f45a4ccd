fn main() -> std::process::ExitCode {
    match sph1d::cli::run(sph1d::cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            sph1d::note!("{}", sph1d::cli::report(&error));
            std::process::ExitCode::from(sph1d::cli::exit_code(&error))
        }
    }
}
