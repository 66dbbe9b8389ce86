//! Lists the iceoryx2 nodes (name, alive or dead) and services of one run's
//! domain, or of iceoryx2's default domain without a run id, for finding
//! what a run left behind:
//! `cargo run --release -p savgs-shell --example iox2_ls [RUN_ID]`.

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use savgs_shell::RunId;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = match std::env::args().nth(1) {
        Some(id) => {
            let run = RunId::new(&id)?;
            println!("run {id}: /dev/shm/{}*, {}", run.shm_prefix(), run.iox_root().display());
            run.iox_config()?
        }
        None => Config::global_config().clone(),
    };
    Node::<ipc::Service>::list(&config, |s| {
        let (state, name) = match &s {
            NodeState::Alive(v) => ("alive", v.details().as_ref().map(|d| d.name().as_str().to_string())),
            NodeState::Dead(v) => ("dead", v.details().as_ref().map(|d| d.name().as_str().to_string())),
            NodeState::Inaccessible(_) => ("inaccessible", None),
            NodeState::Undefined(_) => ("undefined", None),
        };
        println!("node {state:<12} {:<40} {}", name.unwrap_or_default(), s.node_id().value());
        CallbackProgression::Continue
    })?;
    ipc::Service::list(&config, |s| {
        println!("service {:<50} {}", s.static_details.name().as_str(), s.static_details.service_hash().as_str());
        CallbackProgression::Continue
    })?;
    Ok(())
}
