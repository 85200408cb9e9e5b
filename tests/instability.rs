//! Blow-up diagnosis: an unstable run stops with the sphere, the step, the
//! overlap / d and the stiffness or time step that would be stable.

mod common;
use common::*;
use granular::engine::Instability;
use granular::engine::contact::ContactModel;
use granular::engine::particles::{Bodies, Vec3, species};
use std::process::Command;

#[test]
fn soft_contacts_stop_with_an_overlap_diagnosis() {
    let out = Command::new(env!("CARGO_BIN_EXE_granular"))
        .args([
            "run",
            "scenarios/couette.toml",
            "--no-record",
            "--quiet",
            "--duration",
            "1",
            "--set",
            "contact.k1=50",
            "--set",
            "packing.growth_steps=200",
            "--set",
            "run.max_overlap_d=0.05",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("overlap")
            && err.contains("raise contact.k1 to at least")
            && err.contains("step"),
        "{err}"
    );
    // The pair is named, also after a step without contact records (the
    // runner's steps between frames): two different spheres.
    let pair: Vec<usize> = err
        .split("spheres ")
        .nth(1)
        .and_then(|rest| rest.split(" overlap").next())
        .map(|ids| ids.split(" and ").filter_map(|x| x.parse().ok()).collect())
        .unwrap_or_default();
    assert!(pair.len() == 2 && pair[0] != pair[1], "{err}");
}

#[test]
fn a_time_step_far_too_large_is_diagnosed() {
    // Two spheres colliding with dt ~ the whole contact time: overlap explodes or the state turns non-finite.
    let b = head_on_pair(5.0);
    let dt = 2.0 * std::f64::consts::PI * (0.5 * flow_mass() / K1).sqrt();
    let mut sim = simulation(
        b,
        open_box(10.0),
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.1),
        dt,
    );
    sim.params.overlap_limit_d = 0.05;
    let err = (0..1000)
        .find_map(|_| sim.step().err())
        .expect("must become unstable");
    match &err {
        Instability::Overlap {
            overlap_d,
            suggested_k1,
            i,
            j,
            ..
        } => {
            assert!(*overlap_d > 0.05 && *suggested_k1 > K1);
            assert_eq!((*i, *j), (0, 1));
        }
        Instability::NonFinite { .. } | Instability::LeftCell { .. } => {}
    }
    let message = err.to_string();
    assert!(message.contains("unstable at step"), "{message}");
}

#[test]
fn a_sphere_leaving_the_cell_is_diagnosed() {
    let mut b = Bodies::default();
    let i = b.push_dynamic(Vec3::new(0.0, 0.0, 0.0), 0.5 * D, RHO, species::FLOW);
    b.velocity[i] = Vec3::new(0.0, 100.0, 0.0);
    let mut sim = simulation(
        b,
        open_box(0.2),
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.1),
        1e-4,
    );
    let err = (0..1000)
        .find_map(|_| sim.step().err())
        .expect("must leave the cell");
    assert!(matches!(err, Instability::LeftCell { i: 0, .. }), "{err}");
    assert!(err.to_string().contains("left the cell"));
}

#[test]
fn a_non_finite_spin_names_the_lowest_such_sphere() {
    // Spins change only through contact torques, which the drift checks
    // once per sphere's run of impulses: give two spheres with torqued
    // contacts an infinite inverse inertia, their velocities stay finite.
    let o = ["packing.growth_steps=300", "packing.relax_steps=300"].map(String::from);
    let s = granular::config::Scenario::load(std::path::Path::new("scenarios/annulus.toml"), &o)
        .unwrap();
    let mut sim = granular::scenarios::build(&s).unwrap().simulation;
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let mut torqued: Vec<usize> = (sim.neighbours.contact_blocks.iter().flatten())
        .filter(|c| c.moment.norm() > 0.0)
        .map(|c| c.i as usize)
        .collect();
    torqued.sort_unstable();
    torqued.dedup();
    let (a, b) = (torqued[torqued.len() / 3], torqued[2 * torqued.len() / 3]);
    assert!(a < b);
    for k in [b, a] {
        sim.bodies.inv_inertia[k] = f64::INFINITY;
    }
    match sim.step() {
        Err(Instability::NonFinite { i, position, .. }) => {
            assert_eq!(i, a);
            assert!(position.iter().all(|x| x.is_finite()));
        }
        other => panic!("expected a non-finite spin at sphere {a}, got {other:?}"),
    }
}
