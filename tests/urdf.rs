//! The shipped URDF: up to date with its generator, accepted by ROS's parser and by
//! rapier3d-urdf, and mapped from the authors' model.

mod common;

use common::*;
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use signbot::model::Model;
use std::collections::HashSet;
use std::process::Command;

#[test]
fn committed_urdf_matches_its_generator() {
    if !have_tool("python3", "python3") {
        return;
    }
    let generated = python(&["urdf/generate.py".as_ref(), "--stdout".as_ref()]);
    let committed = std::fs::read_to_string(root().join("urdf/signbot.urdf")).unwrap();
    assert!(
        String::from_utf8(generated).unwrap() == committed,
        "urdf/signbot.urdf is stale: run python3 urdf/generate.py"
    );
}

#[test]
fn check_urdf_accepts_it() {
    if !have_tool("check_urdf", "liburdfdom-tools") {
        return;
    }
    let out = Command::new("check_urdf")
        .arg(root().join("urdf/signbot.urdf"))
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("Successfully Parsed XML"), "{text}");
    assert!(
        !text.to_lowercase().contains("error") && !text.to_lowercase().contains("warn"),
        "{text}"
    );
    assert!(text.contains("root Link: world"), "{text}");
}

#[test]
fn rapier3d_urdf_loads_and_steps_it() {
    let path = root().join("urdf/signbot.urdf");
    let options = UrdfLoaderOptions {
        create_colliders_from_collision_shapes: false,
        make_roots_fixed: true,
        squeeze_empty_fixed_links: false,
        ..Default::default()
    };
    let (robot, raw) = UrdfRobot::from_file(&path, options, None).unwrap();
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut multibody = MultibodyJointSet::new();
    let handles = robot.insert_using_multibody_joints(
        &mut bodies,
        &mut colliders,
        &mut multibody,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    assert_eq!(handles.links.len(), raw.links.len());
    assert_eq!(handles.joints.len(), raw.joints.len());
    // A few steps under gravity stay finite.
    let mut pipeline = PhysicsPipeline::new();
    let params = IntegrationParameters {
        dt: 1.0 / 240.0,
        ..Default::default()
    };
    let (mut islands, mut bp, mut np) = (
        IslandManager::new(),
        DefaultBroadPhase::new(),
        NarrowPhase::new(),
    );
    let (mut ij, mut ccd, mut soft) =
        (ImpulseJointSet::new(), CCDSolver::new(), SoftBodySet::new());
    for _ in 0..10 {
        pipeline.step(
            rapier3d::glamx::Vec3::new(0.0, 0.0, -9.81),
            &params,
            &mut islands,
            &mut bp,
            &mut np,
            &mut bodies,
            &mut colliders,
            &mut ij,
            &mut multibody,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
    }
    assert!(bodies.iter().all(|(_, b)| b.translation().is_finite()));
    // Every URDF inertial made it in (the fixed root reports no mass; the world link has none).
    let model = std::sync::Arc::new(Model::signbot());
    let mass: f64 = bodies.iter().map(|(_, b)| b.mass() as f64).sum();
    assert!(
        (mass - model.mass()).abs() < 1e-3,
        "{mass} vs {}",
        model.mass()
    );
}

/// Rows of the mapping table in urdf/README.md: (authors' joint, signbot joints).
fn mapping_table() -> Vec<(String, Vec<String>)> {
    let text = std::fs::read_to_string(root().join("urdf/README.md")).unwrap();
    let ticks = |cell: &str| -> Vec<String> {
        cell.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_owned)
            .collect()
    };
    text.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').collect();
            let first = ticks(cells[1]);
            if cells.len() > 4 {
                (first[0].clone(), ticks(cells[3]))
            } else {
                (String::new(), first)
            }
        })
        .collect()
}

#[test]
fn mapping_table_covers_both_models() {
    let model = std::sync::Arc::new(Model::signbot());
    let ours: HashSet<String> = model.joints().iter().map(|j| j.name.clone()).collect();
    let rows = mapping_table();
    let mut mentioned = HashSet::new();
    for (theirs, joints) in &rows {
        for j in joints {
            assert!(
                ours.contains(j),
                "table row `{theirs}` names `{j}`, which is not in signbot.urdf"
            );
            mentioned.insert(j.clone());
        }
    }
    for d in model.dofs() {
        assert!(
            mentioned.contains(&d.name),
            "{} is missing from urdf/README.md",
            d.name
        );
    }
    let authors: Vec<&String> = rows
        .iter()
        .map(|(a, _)| a)
        .filter(|a| !a.is_empty())
        .collect();
    assert_eq!(authors.len(), 45, "the authors' model has 45 joints");
    if let Some(path) = shared_data("whole_upper_humanoid.urdf") {
        let robot = urdf_rs::read_file(&path).unwrap();
        let listed: HashSet<&str> = authors.iter().map(|s| s.as_str()).collect();
        for j in &robot.joints {
            assert!(
                listed.contains(j.name.as_str()),
                "authors' joint {} is not in the table",
                j.name
            );
        }
        assert_eq!(robot.joints.len(), 45);
    }
}
