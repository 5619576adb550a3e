//! How much proportional force feedback the simulated arm holds in free air, the
//! measure behind the reproduction's reason for its unstable PI/PD rows.

use lab::Scenario;
use lab::reproduce::{FREE_AIR_GAINS_MM_PER_N, free_air_limit, free_air_scenario};

#[test]
fn more_force_feedback_never_restores_free_air_stability_and_filtering_the_reading_does() {
    // Protects the report's explanation of the PI/PD rows that go unstable before
    // contact ("the force law fed the tool's own inertia back"):
    // - monotone: on the fitted cell, once a gain up the ladder is unstable every
    //   larger one is too (more loop gain never buys margin), the smallest holds
    //   (0.005 mm/N moves p_o 0.05 mm for the tool's 10 N weight) and the largest
    //   does not (at 2 mm/N the tool's 0.75 kg alone closes a unit loop at 4 Hz,
    //   inside any servo's bandwidth);
    // - causal: the loop runs through the sensor's reading of the tool's inertia,
    //   so low-passing that reading (the JR3's 1.95 Hz filter instead of the fitted
    //   31.25 Hz) must hold the first gain that was unstable.
    let base = Scenario::default();
    let (limit, stable) = free_air_limit(&base, 2);
    eprintln!("fitted cell: {} ({stable:?})", limit.describe());
    let first_unstable = stable.iter().position(|s| !s).expect("some gain unstable");
    assert!(first_unstable > 0, "{stable:?}");
    assert!(stable[first_unstable..].iter().all(|s| !s), "{stable:?}");
    let g = FREE_AIR_GAINS_MM_PER_N[first_unstable];
    assert_eq!(limit.unstable_mm_per_n, Some(g));
    let mut filtered = base.clone();
    filtered.cell.sensor_filter_hz = 1.953125;
    let r = lab::run(&free_air_scenario(&filtered, g), None, &mut |_| {}).unwrap();
    eprintln!(
        "1.95 Hz filter at {g} mm/N: peak |f| {:.1} N",
        r.metrics.peak_force.0
    );
    assert!(r.stop.is_none(), "{:?}", r.stop);
    assert!(
        r.metrics.peak_force.0 < base.normal_force_n,
        "{:?}",
        r.metrics.peak_force
    );
}
