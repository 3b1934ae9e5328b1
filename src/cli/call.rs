//! `signbot call`: the node's services over DDS, from a process without ROS.

use super::args::choice;
use super::{print_sign_scores, Ctx};
use anyhow::Result;
use clap::{Args, Subcommand};
use signbot::ros::{self, ClientOptions, Mapping};

#[derive(Args)]
pub struct CallArgs {
    #[command(subcommand)]
    what: CallWhat,
    /// Service mapping of the node (`node.service_mapping`).
    #[arg(long, value_parser = choice::<Mapping>(), default_value_t = Mapping::Enhanced, global = true)]
    mapping: Mapping,
}

#[derive(Subcommand)]
enum CallWhat {
    /// Perform signs and wait for the score.
    Perform {
        /// Signs, in order.
        #[arg(required = true)]
        signs: Vec<String>,
        /// Playback speed.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        speed: f64,
        /// Print the response as JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the signs the node knows.
    List,
}

impl CallArgs {
    pub fn run(self, _ctx: &Ctx) -> Result<()> {
        let opts = ClientOptions {
            mapping: self.mapping.into(),
            ..ClientOptions::default()
        };
        match self.what {
            CallWhat::Perform { signs, speed, json } => {
                let r = ros::call_perform(&opts, &signs, speed)?;
                if json {
                    println!("{}", serde_json::to_string(&r)?);
                } else {
                    println!(
                        "{}: {} (score {:.1}, {:.2} s)",
                        if r.success { "ok" } else { "failed" },
                        r.message,
                        r.score,
                        r.duration
                    );
                    print_sign_scores(
                        r.scores
                            .iter()
                            .map(|s| (s.sign.as_str(), s.score, u64::from(s.steps), s.mean_reward)),
                    );
                }
                if !r.success {
                    std::process::exit(1);
                }
            }
            CallWhat::List => {
                let r = ros::call_list(&opts)?;
                for (n, src) in r.names.iter().zip(&r.sources) {
                    println!("{n:<12} {src}");
                }
            }
        }
        Ok(())
    }
}
