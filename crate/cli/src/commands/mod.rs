//! One file per subcommand; [`run`] dispatches.
use crate::args::{Cli, Command};
use footpath::Error;

mod calibrate;
mod convert;
mod decode;
mod eval;
mod settings;
mod simulate;
mod simulate_session;
mod time_column;
mod track;
mod track_batch;
mod track_stream;

/// Run the parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Track(a) => track::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Decode(a) => decode::run(a),
        Command::Settings(a) => settings::run(a),
        Command::Eval(a) => eval::run(a),
        Command::SimulateSession(a) => simulate_session::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Completions(a) => {
            use clap::CommandFactory;
            let mut command = crate::args::Cli::command();
            clap_complete::generate(a.shell, &mut command, "footpath", &mut std::io::stdout());
            Ok(())
        }
    }
}
