//! `signbot model`: the body's joints with their actuator classes, groups and limits.

use super::Ctx;
use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct ModelArgs {}

impl ModelArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let model = &ctx.model;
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
