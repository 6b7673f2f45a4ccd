use clap::Parser;

fn main() -> std::process::ExitCode {
    match sph1d::cli::run(sph1d::cli::Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", sph1d::cli::message(&error));
            std::process::ExitCode::from(sph1d::cli::exit_code(&error))
        }
    }
}
