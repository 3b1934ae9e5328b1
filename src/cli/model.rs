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
        // Where each named place is with every joint at zero, in the base frame: what a
        // new body description's locations are checked against.
        let poses = model.link_poses(&model.zero_pose());
        let locations: Vec<_> = model
            .location_names()
            .into_iter()
            .map(|n| {
                let site = model.location(n).expect("listed");
                (n, model.site_position(site, &poses))
            })
            .collect();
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
                "locations": locations
                    .iter()
                    .map(|(n, p)| json!({"name": n, "position": [p.x, p.y, p.z]}))
                    .collect::<Vec<_>>(),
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
        println!(
            "\n{:<20} {:>7} {:>7} {:>7}",
            "location (zero pose)", "x", "y", "z"
        );
        for (n, p) in &locations {
            println!("{n:<20} {:>7.3} {:>7.3} {:>7.3}", p.x, p.y, p.z);
        }
        Ok(())
    }
}
