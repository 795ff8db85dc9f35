//! The simulator against its own truth: beam-crossing times, inversion of noise-free plots, noise statistics,
//! quantisation, determinism, flight kinematics (turn rate, take-off, landing), coverage and false plots.
#![cfg(feature = "sim")]

use std::f64::consts::PI;
use std::vec::Vec;

use azbias_core::geo::{Geodetic, LocalFrame};
use azbias_core::plot::Altitude;
use azbias_core::sim::{
    quantise, DemoScenario, Flight, FlightState, PaperScenario, Scenario, SimError, SimPlot, TestOptions,
    STANDARD_GRAVITY_MPS2,
};
use nalgebra::Vector3;
use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type Big = Scenario<4, 8, 8>;

fn run<const R: usize, const F: usize, const S: usize>(scenario: &Scenario<R, F, S>, seed: u64) -> Vec<SimPlot> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut plots = Vec::new();
    let summary = scenario.run(&mut rng, |plot| plots.push(plot)).unwrap();
    assert_eq!(summary.plots, plots.len());
    assert_eq!(summary.unconverged, 0);
    plots
}

fn wrap_pi(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
    }
}

fn deg(degrees: f64) -> f64 {
    degrees.to_radians()
}

#[test]
fn plot_time_is_the_beam_crossing() {
    let scenario = Big::mixed(
        &TestOptions {
            radars: 4,
            ..TestOptions::default()
        },
        3,
    )
    .unwrap();
    let plots = run(&scenario, 1);
    assert!(plots.len() > 1000, "{} plots", plots.len());
    let mut last_crossing = [[None::<(f64, f64)>; 8]; 4];
    for plot in &plots {
        let aircraft = plot.aircraft.unwrap();
        let r = usize::from(plot.plot.radar);
        let radar = &scenario.radars()[r];
        let flight = &scenario.flights()[aircraft];
        // The truth position really is the flight's position at the crossing instant.
        let position = flight.position_ecef(plot.true_time_s);
        assert!((position - plot.true_position_ecef).norm() < 1e-9);
        // Independently: the azimuth of that position from the antenna equals the antenna azimuth then.
        let enu = LocalFrame::at(radar.site).enu_from_ecef(&position);
        let azimuth = enu.x.atan2(enu.y);
        let miss = wrap_pi(radar.antenna_azimuth_rad(plot.true_time_s) - azimuth);
        assert!(miss.abs() < 1e-6, "antenna misses the target by {miss} rad");
        assert!(wrap_pi(plot.true_azimuth_rad - azimuth).abs() < 1e-12);
        assert!((plot.true_range_m - enu.norm()).abs() < 1e-6);
        // One plot per revolution: between consecutive crossings of a pair the antenna turns exactly once plus
        // the target's azimuth change, never a double or a skipped scan (no detection losses in this scenario, and
        // every target stays in coverage once it is in).
        if let Some((previous_time, previous_azimuth)) = last_crossing[r][aircraft] {
            let antenna_turn = 2.0 * PI * (plot.true_time_s - previous_time) / radar.rotation_period_s;
            let target_turn = wrap_pi(azimuth - previous_azimuth);
            assert!(
                (antenna_turn - 2.0 * PI - target_turn).abs() < 1e-5,
                "{antenna_turn} vs {target_turn}"
            );
        }
        last_crossing[r][aircraft] = Some((plot.true_time_s, azimuth));
    }
}

#[test]
fn plots_are_in_time_order_across_radars() {
    let plots = run(&PaperScenario::paper_size().unwrap(), 2);
    assert!(plots.windows(2).all(|pair| pair[0].true_time_s <= pair[1].true_time_s));
    // Each radar's time stamps carry its own time bias, so only one radar's stamps are in order.
    for radar in 0..4u8 {
        let stamps: Vec<f64> = plots
            .iter()
            .filter(|p| p.plot.radar == radar)
            .map(|p| p.plot.time_s)
            .collect();
        assert!(!stamps.is_empty());
        assert!(stamps.windows(2).all(|pair| pair[0] <= pair[1]), "radar {radar}");
    }
}

/// The point at slant range `range` and azimuth `azimuth` from the site whose height above the ellipsoid is
/// `height`: the elevation solved by bisection (height grows with elevation at fixed range).
fn invert(site: &Geodetic, range: f64, azimuth: f64, height: f64) -> Vector3<f64> {
    let frame = LocalFrame::at(*site);
    let point = |elevation: f64| {
        let horizontal = range * elevation.cos();
        frame.ecef_from_enu(&Vector3::new(
            horizontal * azimuth.sin(),
            horizontal * azimuth.cos(),
            range * elevation.sin(),
        ))
    };
    let (mut low, mut high) = (-0.3f64, 1.5f64);
    for _ in 0..200 {
        let middle = 0.5 * (low + high);
        if Geodetic::from_ecef(&point(middle)).height_m < height {
            low = middle;
        } else {
            high = middle;
        }
    }
    point(0.5 * (low + high))
}

fn noise_free_inversion(quantised: bool) {
    let options = TestOptions {
        radars: 4,
        errors: [Default::default(); 4],
        quantise: quantised,
        ..TestOptions::default()
    };
    let mut scenario = Big::mixed(&options, 2).unwrap();
    scenario.without_noise();
    let plots = run(&scenario, 3);
    assert!(plots.len() > 500);
    for plot in &plots {
        let site = &scenario.radars()[usize::from(plot.plot.radar)].site;
        let true_height = Geodetic::from_ecef(&plot.true_position_ecef).height_m;
        let position = invert(site, plot.plot.range_m, plot.plot.azimuth_rad, true_height);
        let error = (position - plot.true_position_ecef).norm();
        // At fixed height a range error moves the point along the ground by error / cos(elevation).
        let enu = LocalFrame::at(*site).enu_from_ecef(&plot.true_position_ecef);
        let cos_elevation = enu.xy().norm() / enu.norm();
        let bound = if quantised {
            0.5 * quantise::RANGE_LSB_M / cos_elevation + 0.5 * quantise::AZIMUTH_LSB_RAD * plot.true_range_m + 1e-3
        } else {
            1e-4
        };
        assert!(
            error <= bound,
            "error {error} m > {bound} m at range {}",
            plot.true_range_m
        );
        // Mode C: pressure altitude plus the weather offset is the true height, within the 25 ft quantisation.
        let Some(Altitude::Pressure { metres }) = plot.plot.altitude else {
            panic!("Mode C missing")
        };
        let altitude_error = metres + scenario.weather_offset_m - true_height;
        let altitude_bound = if quantised {
            0.5 * quantise::ALTITUDE_LSB_M + 1e-6
        } else {
            1e-6
        };
        assert!(
            altitude_error.abs() <= altitude_bound,
            "altitude error {altitude_error}"
        );
    }
}

#[test]
fn noise_free_unbiased_plots_invert_to_truth_within_quantisation() {
    noise_free_inversion(true);
}

#[test]
fn noise_free_unbiased_unquantised_plots_invert_exactly() {
    noise_free_inversion(false);
}

#[test]
fn azimuth_range_and_time_errors_have_the_commanded_model_and_sigma() {
    let scenario = PaperScenario::paper_size().unwrap();
    let plots = run(&scenario, 4);
    for (r, radar) in scenario.radars().iter().enumerate() {
        let errors: Vec<(f64, f64)> = plots
            .iter()
            .filter(|plot| usize::from(plot.plot.radar) == r)
            .map(|plot| {
                // What is left once the commanded systematic errors are taken off: the noise.
                let errors = &radar.errors;
                (
                    wrap_pi(
                        plot.plot.azimuth_rad - plot.true_azimuth_rad - errors.azimuth_error_rad(plot.true_azimuth_rad),
                    ),
                    plot.plot.range_m - errors.measured_range_m(plot.true_range_m),
                )
            })
            .collect();
        // Time stamps carry the time bias to within the 1/128 s quantisation.
        for plot in plots.iter().filter(|plot| usize::from(plot.plot.radar) == r) {
            let stamp_error = plot.plot.time_s - plot.true_time_s - radar.errors.time_bias_s;
            assert!(
                stamp_error.abs() <= 0.5 / 128.0 + 1e-9,
                "radar {r}: time stamp off by {stamp_error} s"
            );
        }
        let n = errors.len() as f64;
        assert!(n > 250.0, "radar {r}: {n} plots");
        let statistics = |values: &mut dyn Iterator<Item = f64>| {
            let values: Vec<f64> = values.collect();
            let mean = values.iter().sum::<f64>() / n;
            let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
            (mean, variance.sqrt())
        };
        let (mean_az, std_az) = statistics(&mut errors.iter().map(|e| e.0));
        let (mean_range, std_range) = statistics(&mut errors.iter().map(|e| e.1));
        // Quantisation adds LSB^2/12 of variance; four standard errors of tolerance.
        let sigma_az = (radar.sigma_azimuth_rad.powi(2) + quantise::AZIMUTH_LSB_RAD.powi(2) / 12.0).sqrt();
        let sigma_range = (radar.sigma_range_m.powi(2) + quantise::RANGE_LSB_M.powi(2) / 12.0).sqrt();
        assert!(mean_az.abs() < 4.0 * sigma_az / n.sqrt(), "radar {r} mean {mean_az}");
        assert!(
            (std_az - sigma_az).abs() < 4.0 * sigma_az / (2.0 * n).sqrt(),
            "radar {r} std {std_az}"
        );
        assert!(
            mean_range.abs() < 4.0 * sigma_range / n.sqrt(),
            "radar {r} range mean {mean_range}"
        );
        assert!(
            (std_range - sigma_range).abs() < 4.0 * sigma_range / (2.0 * n).sqrt(),
            "radar {r} {std_range}"
        );
    }
}

fn is_multiple(value: f64, lsb: f64) -> bool {
    let counts = value / lsb;
    (counts - counts.round()).abs() < 1e-6
}

#[test]
fn plots_are_quantised_to_asterix_lsbs() {
    let scenario = Big::mixed(&TestOptions::default(), 2).unwrap();
    let plots = run(&scenario, 5);
    assert!((quantise::AZIMUTH_LSB_RAD.to_degrees() - 360.0 / 65_536.0).abs() < 1e-15);
    assert!((quantise::RANGE_LSB_M - 1852.0 / 256.0).abs() < 1e-15);
    assert!((quantise::ALTITUDE_LSB_M - 25.0 * 0.3048).abs() < 1e-15);
    assert_eq!(quantise::TIME_LSB_S, 1.0 / 128.0);
    for plot in &plots {
        assert!(
            is_multiple(plot.plot.range_m, quantise::RANGE_LSB_M),
            "range {}",
            plot.plot.range_m
        );
        assert!(is_multiple(plot.plot.azimuth_rad, quantise::AZIMUTH_LSB_RAD));
        assert!((0.0..2.0 * PI).contains(&plot.plot.azimuth_rad));
        assert!(is_multiple(plot.plot.time_s, quantise::TIME_LSB_S));
        let time_bias = scenario.radars()[usize::from(plot.plot.radar)].errors.time_bias_s;
        assert!((plot.plot.time_s - plot.true_time_s - time_bias).abs() <= 0.5 * quantise::TIME_LSB_S + 1e-9);
        assert!(is_multiple(
            plot.plot.altitude.unwrap().metres(),
            quantise::ALTITUDE_LSB_M
        ));
    }
}

#[test]
fn same_seed_same_plots_different_seed_different_plots() {
    let scenario = DemoScenario::demo().unwrap();
    let first = run(&scenario, 7);
    assert_eq!(first, run(&scenario, 7));
    let other = run(&scenario, 8);
    assert_eq!(first.len(), other.len());
    assert_ne!(first, other);
    // The crossing instants and truth do not depend on the seed (no detection losses here); the noise does.
    assert!(first.iter().zip(&other).all(|(a, b)| a.true_time_s == b.true_time_s));
    assert!(first.iter().zip(&other).any(|(a, b)| a.plot.range_m != b.plot.range_m));
}

#[test]
fn presets_have_the_documented_sizes() {
    let demo = run(&DemoScenario::demo().unwrap(), 9);
    assert!((540..=600).contains(&demo.len()), "demo: {} plots", demo.len());
    assert!(demo
        .iter()
        .all(|plot| plot.mode_s_address == Some(0x155A01) && plot.mode3a == Some(0o2301)));
    let paper = run(&PaperScenario::paper_size().unwrap(), 9);
    assert!((1850..=2000).contains(&paper.len()), "paper: {} plots", paper.len());
    // The third aircraft carries only a Mode 3/A code.
    assert!(paper
        .iter()
        .filter(|plot| plot.aircraft == Some(2))
        .all(|plot| plot.mode_s_address.is_none()));
    assert!(paper
        .iter()
        .filter(|plot| plot.aircraft == Some(2))
        .all(|plot| plot.mode3a == Some(0o4521)));
    assert_eq!(Scenario::<2, 1, 3>::demo(), Err(SimError::TooManyRadars));
    assert_eq!(Scenario::<3, 1, 2>::demo(), Err(SimError::TooManySegments));
    assert_eq!(Scenario::<4, 2, 5>::paper_size(), Err(SimError::TooManyFlights));
}

/// Heading (rad) of the horizontal displacement from `a` to `b` in `frame`.
fn heading_in(frame: &LocalFrame, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = frame.enu_from_ecef(b) - frame.enu_from_ecef(a);
    d.x.atan2(d.y)
}

#[test]
fn coordinated_turn_has_the_commanded_rate_and_radius() {
    let scenario = Big::turn(&TestOptions::default()).unwrap();
    let flight = &scenario.flights()[0];
    let t0 = flight.start_s() + 120.0; // the turn: 270 degrees at 3 deg/s, 200 m/s
    let frame = LocalFrame::at(flight.state(t0).position);
    let h = 0.01;
    let heading = |t: f64| heading_in(&frame, &flight.position_ecef(t - h), &flight.position_ecef(t + h));
    let (t1, t2) = (t0 + 5.0, t0 + 85.0);
    // 80 s at 3 deg/s is 240 degrees: -120 after wrapping.
    let rate = (wrap_pi(heading(t2) - heading(t1)) + 2.0 * PI) / (t2 - t1);
    assert!((rate - deg(3.0)).abs() < 1e-6, "turn rate {} deg/s", rate.to_degrees());
    // Speed and radius v / omega from three points.
    let p = |t: f64| frame.enu_from_ecef(&flight.position_ecef(t));
    let speed = (p(t0 + 40.0 + h) - p(t0 + 40.0 - h)).xy().norm() / (2.0 * h);
    assert!((speed - 200.0).abs() < 1e-3, "speed {speed}");
    let (a, b, c) = (p(t0 + 10.0).xy(), p(t0 + 40.0).xy(), p(t0 + 70.0).xy());
    let cross = (b - a).perp(&(c - a));
    let radius = (b - a).norm() * (c - b).norm() * (c - a).norm() / (2.0 * cross.abs());
    assert!((radius - 200.0 / deg(3.0)).abs() < 0.5, "radius {radius}");
    // Right turn: the heading increases.
    assert!(cross < 0.0);
    // The heading before the turn is the commanded 010 and after it 010 + 270 = 280, up to the convergence of
    // the meridians (local headings, 10 to 30 km from the start).
    let before = flight.state(t0 - 60.0).heading_rad - deg(10.0);
    let after = flight.state(t0 + 150.0).heading_rad - deg(280.0);
    assert!(before.abs() < 1e-3 && after.abs() < 3e-3, "{before} {after}");
    // Height is constant above the ellipsoid through the turn.
    for t in [t0, t0 + 30.0, t0 + 60.0, t0 + 90.0] {
        assert!((Geodetic::from_ecef(&flight.position_ecef(t)).height_m - 8000.0).abs() < 1e-6);
    }
}

#[test]
fn bank_angle_gives_the_coordinated_turn_rate() {
    let start = FlightState {
        time_s: 0.0,
        position: Geodetic::from_degrees(56.7, 60.8, 5000.0),
        heading_rad: 0.0,
        speed_mps: 150.0,
        vertical_rate_mps: 0.0,
    };
    let mut flight: Flight<2> = Flight::new(start);
    flight.turn_bank(deg(-90.0), deg(25.0)).unwrap();
    let rate = STANDARD_GRAVITY_MPS2 * deg(25.0).tan() / 150.0;
    assert!((flight.end_s() - deg(90.0) / rate).abs() < 1e-9);
    // Turned through 90 degrees to the left in the turn's own horizontal frame (the local heading at the end differs
    // by the convergence of the meridians).
    let frame = LocalFrame::at(start.position);
    let t = flight.end_s();
    let final_heading = heading_in(&frame, &flight.position_ecef(t - 0.01), &flight.position_ecef(t));
    // (the chord over the last 0.01 s points along the heading 0.005 s before the end)
    assert!(
        wrap_pi(final_heading - deg(270.0) - 0.005 * rate).abs() < 1e-6,
        "{}",
        final_heading.to_degrees()
    );
    let radius = frame.enu_from_ecef(&flight.position_ecef(t)).xy().norm() / 2f64.sqrt();
    assert!((radius - 150.0 / rate).abs() < 0.01, "radius {radius}");
    assert_eq!(flight.turn(1.0, 0.0).err(), Some(SimError::InvalidSegment));
    assert_eq!(flight.straight(-1.0).err(), Some(SimError::InvalidSegment));
    flight.straight(10.0).unwrap();
    assert_eq!(flight.straight(10.0).err(), Some(SimError::TooManySegments));
}

#[test]
fn takeoff_starts_on_the_ground_at_runway_height() {
    let scenario = Big::takeoff(&TestOptions::default()).unwrap();
    let flight = &scenario.flights()[0];
    let t0 = flight.start_s();
    let runway = Geodetic::from_degrees(56.7380, 60.7650, 230.0);
    let start = Geodetic::from_ecef(&flight.position_ecef(t0));
    assert!((start.height_m - 230.0).abs() < 1e-6);
    assert!((flight.position_ecef(t0) - runway.to_ecef()).norm() < 1e-6);
    assert_eq!(flight.state(t0).speed_mps, 0.0);
    // At rest at brake release: after 0.1 s it has moved only a t^2 / 2 (a = 75/35 m/s^2).
    assert!((flight.position_ecef(t0 + 0.1) - runway.to_ecef()).norm() < 0.5 * (75.0 / 35.0) * 0.01 + 1e-6);
    // On the runway for the whole ground roll, along the runway heading.
    let frame = LocalFrame::at(runway);
    for t in [5.0, 15.0, 30.0, 35.0] {
        let position = flight.position_ecef(t0 + t);
        assert!((Geodetic::from_ecef(&position).height_m - 230.0).abs() < 1e-6);
        let heading = heading_in(&frame, &runway.to_ecef(), &position);
        assert!((heading - deg(76.0)).abs() < 1e-6);
    }
    let roll = frame.enu_from_ecef(&flight.position_ecef(t0 + 35.0)).xy().norm();
    assert!((roll - 0.5 * 75.0 * 35.0).abs() < 1e-3, "ground roll {roll} m");
    // Airborne after rotation, climbing.
    let h = |t: f64| Geodetic::from_ecef(&flight.position_ecef(t0 + t)).height_m;
    assert!(h(36.0) > 230.0 && h(39.0) > h(37.0) && h(100.0) > h(39.0));
    assert!((h(39.0 + 120.0) - (230.0 + 0.5 * 12.0 * 4.0 + 12.0 * 120.0)).abs() < 1e-6);
}

#[test]
fn landing_touches_down_at_runway_height() {
    let scenario = Big::landing(&TestOptions::default()).unwrap();
    let flight = &scenario.flights()[0];
    let touchdown_s = 36_300.0;
    let h = |t: f64| Geodetic::from_ecef(&flight.position_ecef(t)).height_m;
    assert!((h(touchdown_s) - 230.0).abs() < 1e-6);
    assert!((h(touchdown_s + 20.0) - 230.0).abs() < 1e-6);
    assert!(h(touchdown_s - 1.0) > 230.0 && h(touchdown_s - 1.0) < 231.0);
    assert!((h(flight.start_s()) - 230.0 - 70.0 * deg(3.0).tan() * 183.0).abs() < 1e-6);
    assert!(flight.state(touchdown_s - 100.0).vertical_rate_mps < -3.0);
    assert!(flight.state(touchdown_s).vertical_rate_mps.abs() < 1e-9);
    // Touchdown within a few metres of the aim point, 3 km east along the runway from its western end.
    let runway = LocalFrame::at(Geodetic::from_degrees(56.7380, 60.7650, 230.0));
    let touchdown = runway.enu_from_ecef(&flight.position_ecef(touchdown_s));
    let aim = Vector3::new(3000.0 * deg(76.0).sin(), 3000.0 * deg(76.0).cos(), touchdown.z);
    assert!(
        (touchdown - aim).norm() < 5.0,
        "touchdown {} m off",
        (touchdown - aim).norm()
    );
}

#[test]
fn detection_probability_false_plots_and_mode_c_switches() {
    let options = TestOptions {
        radars: 2,
        mode_c: false,
        ..TestOptions::default()
    };
    let mut scenario = Big::straight(&options, 3).unwrap();
    for radar in scenario.radars_mut() {
        radar.detection_probability = 0.8;
        radar.false_plots_per_scan = 2.0;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut plots = Vec::new();
    let summary = scenario.run(&mut rng, |plot| plots.push(plot)).unwrap();
    let real = plots.iter().filter(|plot| plot.aircraft.is_some()).count() as f64;
    let crossings = real + summary.missed as f64;
    let detected = real / crossings;
    assert!(
        (detected - 0.8).abs() < 4.0 * (0.8f64 * 0.2 / crossings).sqrt(),
        "detected {detected}"
    );
    // False plots: Poisson, 2 per scan of each radar over the 600 s window.
    let expected = 2.0 * 600.0 / 4.8 + 2.0 * 600.0 / 6.0;
    let false_plots = plots.iter().filter(|plot| plot.aircraft.is_none()).count();
    assert_eq!(false_plots, summary.false_plots);
    assert!(
        (false_plots as f64 - expected).abs() < 5.0 * expected.sqrt(),
        "{false_plots} false plots"
    );
    for plot in &plots {
        assert!(plot.plot.altitude.is_none(), "Mode C reported by a radar without it");
        match plot.aircraft {
            None => {
                assert!(plot.mode_s_address.is_none() && plot.mode3a.is_none());
                assert!(plot.true_range_m <= 250_000.0);
            }
            Some(2) => assert!(plot.mode_s_address.is_none() && plot.mode3a == Some(0o1002)),
            Some(i) => assert_eq!(plot.mode_s_address, Some(0x155B00 + i as u32)),
        }
    }
    assert!(plots.windows(2).all(|pair| pair[0].true_time_s <= pair[1].true_time_s));
}

#[test]
fn coverage_limits_drop_plots() {
    let mut scenario = DemoScenario::demo().unwrap();
    for radar in scenario.radars_mut() {
        radar.max_range_m = 100_000.0;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let mut farthest = 0.0f64;
    let summary = scenario
        .run(&mut rng, |plot| farthest = farthest.max(plot.true_range_m))
        .unwrap();
    assert!(summary.out_of_coverage > 0);
    assert!(farthest <= 100_000.0);
    // The take-off is hidden from the Koltsovo radar while it rolls: below the minimum elevation.
    let scenario = Big::takeoff(&TestOptions {
        radars: 2,
        ..TestOptions::default()
    })
    .unwrap();
    let plots = run(&scenario, 13);
    let first = plots.iter().find(|plot| plot.plot.radar == 0).unwrap();
    assert!(first.true_time_s > scenario.flights()[0].start_s() + 35.0);
}

#[test]
fn flights_are_continuous_and_fly_at_their_state_speed() {
    let scenario = Big::mixed(&TestOptions::default(), 3).unwrap();
    for flight in scenario.flights() {
        let mut t = flight.start_s();
        while t + 0.5 <= flight.end_s() {
            let step = flight.position_ecef(t + 0.5) - flight.position_ecef(t);
            let state = flight.state(t + 0.25);
            let speed = (state.speed_mps.powi(2) + state.vertical_rate_mps.powi(2)).sqrt();
            // Through every segment boundary too: the mean speed over 0.5 s is the state's speed at mid-step.
            assert!(
                (step.norm() / 0.5 - speed).abs() < 0.5,
                "at {t}: {} vs {speed}",
                step.norm() / 0.5
            );
            t += 0.5;
        }
    }
}
