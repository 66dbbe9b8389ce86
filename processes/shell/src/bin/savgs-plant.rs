//! `savgs-plant`: the vehicle process, time master of the run.
//!
//! savgs-plant --run-id ID --maneuver FILE [--preset DIR] [--mode lockstep|realtime]
//!             [--case passive|savgs|savgs-offset] [--steps N] [--cpu N]
//!             [--incarnation N] [--null-model]

use savgs_ipc_types::SenderId;
use savgs_shell::convert::plant::PlantActor;
use savgs_shell::process::{exit_reporting, install_stop_handler};
use savgs_shell::protocol::NullPlant;
use savgs_shell::{PlantArgs, PlantLoop, ProcessError, Setup};

const WHO: &str = "plant";

fn run(args: &PlantArgs) -> Result<(), ProcessError> {
    install_stop_handler(WHO)?;
    let setup = Setup::load(WHO, SenderId::Plant, &args.common)?;
    // Build the model before opening the services, so that a bad preset
    // fails before the process reports ready.
    let model = if setup.null_model {
        None
    } else {
        let plant = savgs_plant::Plant::new(&setup.preset, &setup.maneuver).map_err(|e| ProcessError::Model { who: WHO, message: e.to_string() })?;
        Some(PlantActor(plant))
    };
    let dt_s = setup.dt_s;
    let ports = PlantLoop::open(setup)?;
    match model {
        Some(m) => ports.run(m)?,
        None => ports.run(NullPlant::new(dt_s))?,
    };
    Ok(())
}

fn main() {
    let args = PlantArgs::from_env();
    std::process::exit(exit_reporting(run(&args), &args.common, SenderId::Plant));
}
