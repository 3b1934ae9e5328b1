//! `signbot model`: the body's joints with their actuator classes, groups and limits.

use super::Ctx;
use anyhow::Result;
use clap::Args;
use serde_json::json;

#[derive(Args)]
pub struct ModelArgs {
    /// One JSON object (the body, and per joint its class's PD gains too), for scripts such
    /// as a simulated robot that must drive the same joints.
    #[arg(long)]
    json: bool,
}

impl ModelArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let model = &ctx.model;
        if self.json {
            let joints: Vec<_> = model
                .dofs()
                .iter()
                .map(|d| {
                    let pd = model.gains().get(&d.class);
                    json!({
                        "name": d.name,
                        "class": d.class.key(),
                        "group": model.groups()[d.group].name,
                        "lower": d.lower,
                        "upper": d.upper,
                        "effort": d.effort,
                        "velocity": d.velocity,
                        "kp": pd.map(|p| p.kp),
                        "kd": pd.map(|p| p.kd),
                        "max_torque": pd.map(|p| p.max_torque),
                        "armature": pd.map(|p| p.armature),
                        "coulomb_friction": pd.map(|p| p.coulomb_friction),
                        "viscous_friction": pd.map(|p| p.viscous_friction),
                    })
                })
                .collect();
            let body = json!({
                "name": model.name,
                "links": model.links().len(),
                "dofs": model.ndofs(),
                "mass_kg": model.mass(),
                "servo": model.servo(),
                "joints": joints,
            });
            println!("{body}");
            return Ok(());
        }
        println!(
            "{}: {} links, {} DoF, {:.2} kg",
            model.name,
            model.links().len(),
            model.ndofs(),
            model.mass()
        );
        println!(
            "{:<34} {:<17} {:<20} {:>7} {:>7} {:>6}",
            "joint", "class", "group", "lower", "upper", "effort"
        );
        for d in model.dofs() {
            println!(
                "{:<34} {:<17} {:<20} {:>7.2} {:>7.2} {:>6.0}",
                d.name,
                d.class.key(),
                model.groups()[d.group].name,
                d.lower,
                d.upper,
                d.effort
            );
        }
        Ok(())
    }
}
