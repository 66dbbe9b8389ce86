//! `savgs-supervisor`: the supervisory pitch controller.
//!
//! savgs-supervisor --run-id ID --maneuver FILE [--preset DIR] [--offset on|off]
//!                  [--mode lockstep|realtime] [--case savgs|savgs-offset]
//!                  [--steps N] [--cpu N] [--incarnation N] [--null-model]

use savgs_ipc_types::SenderId;
use savgs_shell::convert::supervisor::SupervisorActor;
use savgs_shell::process::{exit_reporting, install_stop_handler, OnOff};
use savgs_shell::protocol::NullSupervisor;
use savgs_shell::{ProcessError, Setup, SupervisorArgs, SupervisorLoop};

const WHO: &str = "supervisor";

fn run(args: &SupervisorArgs) -> Result<(), ProcessError> {
    install_stop_handler(WHO)?;
    let setup = Setup::load(WHO, SenderId::Supervisor, &args.common)?;
    if !setup.case.is_active() {
        return Err(ProcessError::Args { who: WHO, message: "the passive case has no supervisor".into() });
    }
    let offset = match args.offset {
        None => setup.case.uses_offset(),
        Some(o) => {
            let on = o == OnOff::On;
            if on != setup.case.uses_offset() {
                return Err(ProcessError::Args {
                    who: WHO,
                    message: format!("--offset {} contradicts --case {}", if on { "on" } else { "off" }, setup.case),
                });
            }
            on
        }
    };
    if setup.null_model {
        SupervisorLoop::open(setup)?.run(NullSupervisor)?;
    } else {
        let sup = savgs_supervisor::Supervisor::new(&setup.preset.control, offset, setup.dt_s);
        SupervisorLoop::open(setup)?.run(SupervisorActor(sup))?;
    }
    Ok(())
}

fn main() {
    let args = SupervisorArgs::from_env();
    std::process::exit(exit_reporting(run(&args), &args.common, SenderId::Supervisor));
}
