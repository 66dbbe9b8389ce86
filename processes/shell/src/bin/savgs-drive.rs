//! `savgs-drive`: one corner's actuator drive.
//!
//! savgs-drive --corner FL|FR|RL|RR --run-id ID --maneuver FILE [--preset DIR]
//!             [--mode lockstep|realtime] [--case savgs|savgs-offset] [--steps N]
//!             [--cpu N] [--incarnation N] [--null-model]

use savgs_ipc_types::SenderId;
use savgs_shell::convert::drive::DriveActor;
use savgs_shell::process::{exit_reporting, install_stop_handler};
use savgs_shell::protocol::NullDrive;
use savgs_shell::{DriveArgs, DriveLoop, ProcessError, Setup};

/// The name in messages: `drive RL`.
fn who(corner: savgs_config::Corner) -> &'static str {
    SenderId::drive(corner as usize).map(SenderId::name).unwrap_or("drive")
}

fn run(args: &DriveArgs) -> Result<(), ProcessError> {
    let corner = args.corner;
    let who = who(corner);
    install_stop_handler(who)?;
    let sender = SenderId::drive(corner as usize).expect("corner index 0..4");
    let setup = Setup::load(who, sender, &args.common)?;
    if !setup.case.is_active() {
        return Err(ProcessError::Args { who, message: "the passive case has no drives".into() });
    }
    if setup.null_model {
        DriveLoop::open(setup, corner)?.run(|_| Ok(NullDrive { corner: corner as usize }))?;
    } else {
        let preset = setup.preset.clone();
        let envelope = setup.maneuver.actuator_envelope;
        DriveLoop::open(setup, corner)?.run(|plant| DriveActor::new(&preset, corner, envelope, plant))?;
    }
    Ok(())
}

fn main() {
    let args = DriveArgs::from_env();
    let sender = SenderId::drive(args.corner as usize).expect("corner index 0..4");
    std::process::exit(exit_reporting(run(&args), &args.common, sender));
}
