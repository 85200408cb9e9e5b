//! Intruder physics (SPEC §7.2, §7.5): a phi = 2 intruder started at the wall
//! of the Couette cell ends up nearer the centre; in the annulus slice a
//! phi = 2 intruder rises from the floor.

use granular::config::Scenario;
use granular::runner::Runner;
use std::path::Path;

#[test]
fn large_intruder_migrates_from_the_wall_toward_the_centre() {
    let s = Scenario::load(Path::new("scenarios/intruder.toml"), &[]).unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    let i = runner.sim.intruders[0];
    let y_start = runner.last_frame.as_ref().unwrap().intruders[0].y_star;
    assert!(
        y_start.abs() < 0.02,
        "starts at the lower wall: Y* = {y_start}"
    );
    let mut late = vec![];
    runner
        .run_for(8.0, |sim| {
            if sim.time > 6.0 {
                late.push(sim.bodies.position[i].y);
            }
        })
        .unwrap();
    let r = runner.report();
    let h = runner.derived.lengths[1];
    let mean_late = late.iter().sum::<f64>() / late.len() as f64 / h;
    eprintln!(
        "intruder: Y*(0) = {y_start:.3}, mean y/H over 6-8 s = {mean_late:.3}, T_c = {:?}",
        r.intruders[0].critical_time
    );
    assert!(
        (mean_late - 0.5).abs() < 0.5 - 0.15,
        "must end nearer the centre: mean y/H {mean_late}"
    );
    // It has moved off the wall: the lowest strips were left behind.
    assert!(
        runner.diagnostics.intruder_stats()[0].samples[1..]
            .iter()
            .sum::<f64>()
            > 0.0
    );
    eprintln!(
        "contact asymmetry Delta per strip: contacts per frame {:?}, events {:?}",
        r.intruders[0].contacts_per_frame.asymmetry, r.intruders[0].events_per_second.asymmetry
    );
}

#[test]
fn annulus_intruder_rises_from_the_floor() {
    let s = Scenario::load(Path::new("scenarios/annulus.toml"), &[]).unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    let i = runner.sim.intruders[0];
    let d = runner.derived.diameter;
    let z0 = runner.sim.bodies.position[i].z;
    assert!((z0 - d).abs() < 0.01 * d, "starts on the floor: z = {z0}");
    runner.run_for(8.0, |_| {}).unwrap();
    let r = runner.report();
    let z = runner.sim.bodies.position[i].z;
    let bed = runner.last_frame.as_ref().unwrap().bed_height.unwrap();
    eprintln!(
        "annulus: z0 = {:.2} d, z(8 s) = {:.2} d, bed height {:.2} d, rise time {:?} s",
        z0 / d,
        z / d,
        bed / d,
        r.intruders[0].rise_time
    );
    assert!(
        z - z0 > 1.0 * d,
        "intruder must rise by more than one diameter: {z0} -> {z}"
    );
}
