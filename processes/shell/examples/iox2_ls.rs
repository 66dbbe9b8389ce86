//! Lists every iceoryx2 node (name, alive or dead) and service of this
//! machine, for finding what a run left behind:
//! `cargo run --release -p savgs-shell --example iox2_ls [PREFIX]`.

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let prefix = std::env::args().nth(1).unwrap_or_default();
    let config = Config::global_config();
    Node::<ipc::Service>::list(config, |s| {
        let (state, name) = match &s {
            NodeState::Alive(v) => ("alive", v.details().as_ref().map(|d| d.name().as_str().to_string())),
            NodeState::Dead(v) => ("dead", v.details().as_ref().map(|d| d.name().as_str().to_string())),
            NodeState::Inaccessible(_) => ("inaccessible", None),
            NodeState::Undefined(_) => ("undefined", None),
        };
        let name = name.unwrap_or_default();
        if name.starts_with(&prefix) {
            println!("node {state:<12} {:<40} {}", name, s.node_id().value());
        }
        CallbackProgression::Continue
    })?;
    ipc::Service::list(config, |s| {
        let name = s.static_details.name().as_str();
        if name.starts_with(&prefix) {
            println!("service {:<50} {}", name, s.static_details.service_hash().as_str());
        }
        CallbackProgression::Continue
    })?;
    Ok(())
}
