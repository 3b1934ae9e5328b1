//! `signbot echo`: print a running node's messages as JSON lines.

use super::Ctx;
use anyhow::Result;
use clap::{Args, ValueEnum};
use signbot::ros::{self, ClientOptions};

#[derive(Args)]
pub struct EchoArgs {
    /// The topic.
    #[arg(value_enum)]
    topic: EchoTopic,
    /// Messages to print.
    #[arg(long, default_value_t = 1)]
    count: usize,
}

#[derive(Clone, Copy, ValueEnum)]
enum EchoTopic {
    /// /joint_states.
    #[value(name = "joint_states")]
    JointStates,
}

impl EchoArgs {
    pub fn run(self, _ctx: &Ctx) -> Result<()> {
        match self.topic {
            EchoTopic::JointStates => {
                ros::echo_joint_states(&ClientOptions::default(), self.count, |m| {
                    println!("{}", serde_json::to_string(m).expect("messages serialise"));
                })?;
            }
        }
        Ok(())
    }
}
