use super::*;

const GAMMA: f64 = 1.4;

fn st(density: f64, velocity: f64, pressure: f64) -> FluidState {
    FluidState::new(density, velocity, pressure)
}

fn sod() -> (FluidState, FluidState) {
    (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1))
}

/// Largest absolute difference between the fields of two states.
fn diff(a: FluidState, b: FluidState) -> f64 {
    let dd = (a.density - b.density).abs();
    dd.max((a.velocity - b.velocity).abs())
        .max((a.pressure - b.pressure).abs())
}

/// `actual` must round to Toro's `printed` value at its printed decimals (plus slack).
fn assert_printed(what: &str, actual: f64, printed: &str) {
    let decimals = printed.split_once('.').map_or(0, |(_, frac)| frac.len()) as i32;
    let value: f64 = printed.parse().unwrap();
    let ok = (actual - value).abs() <= 0.5 * 10f64.powi(-decimals) * 1.001;
    assert!(ok, "{what}: {actual} vs printed {printed}");
}

fn star(rp: &ExactRiemann) -> [f64; 4] {
    let (p, u) = (rp.star_pressure(), rp.star_velocity());
    [p, u, rp.star_density_left(), rp.star_density_right()]
}

#[test]
fn toro_table_4_2_star_states() {
    // Toro tables 4.1/4.2: left, right, printed [p*, u*, rho*L, rho*R].
    #[rustfmt::skip]
    let cases = [
        (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1), ["0.30313", "0.92745", "0.42632", "0.26557"]),
        (st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4), ["0.00189", "0.00000", "0.02185", "0.02185"]),
        (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), ["460.894", "19.5975", "0.57506", "5.99924"]),
        (st(1.0, 0.0, 0.01), st(1.0, 0.0, 100.0), ["46.0950", "-6.19633", "5.99242", "0.57511"]),
    ];
    let test5 = ["1691.64", "8.68975", "14.2823", "31.0426"];
    let names = ["p*", "u*", "rho*L", "rho*R"];
    let mut solved = Vec::new();
    for (i, (l, r, expect)) in cases.into_iter().enumerate() {
        let rp = ExactRiemann::new(l, r, GAMMA).expect("Toro test solves");
        for ((name, got), printed) in names.iter().zip(star(&rp)).zip(expect) {
            assert_printed(&format!("test {} {name}", i + 1), got, printed);
        }
        solved.push(rp);
    }
    // Test 5 collides the shocked states of tests 3 and 4. From the unrounded states it
    // reproduces every printed digit; from the 6-digit inputs of table 4.1 it is within 5e-6.
    let (a, b) = (solved[2], solved[3]);
    let left = st(a.star_density_right(), a.star_velocity(), a.star_pressure());
    let right = st(b.star_density_left(), b.star_velocity(), b.star_pressure());
    let chained = star(&ExactRiemann::new(left, right, GAMMA).unwrap());
    let l5 = st(5.99924, 19.5975, 460.894);
    let rounded = star(&ExactRiemann::new(l5, st(5.99242, -6.19633, 46.0950), GAMMA).unwrap());
    for (i, printed) in test5.into_iter().enumerate() {
        assert_printed(
            &format!("test 5 (chained) {}", names[i]),
            chained[i],
            printed,
        );
        let (name, got, e) = (names[i], rounded[i], printed.parse::<f64>().unwrap());
        assert!(((got - e) / e).abs() < 5e-6, "test 5 {name}: {got}");
    }
}

#[test]
fn sampled_profile_conserves_mass_momentum_energy() {
    let (sod_l, sod_r) = sod();
    let blast = (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), 40.0, 16_000_000);
    for (l, r, h, n) in [(sod_l, sod_r, 2.0, 4_000_000), blast] {
        let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
        // Midpoint rule on [-h, h] at t = 1 (x = xi); the far states stay untouched.
        let dx = 2.0 * h / n as f64;
        let (mut mass, mut momentum, mut energy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let s = rp.sample(-h + (i as f64 + 0.5) * dx);
            let e = s.specific_energy(GAMMA) + 0.5 * s.velocity * s.velocity;
            mass += s.density * dx;
            momentum += s.density * s.velocity * dx;
            energy += s.density * e * dx;
        }
        // Far velocities vanish: mass and energy fluxes cancel, momentum gains (p_L - p_R) t.
        let e = |s: FluidState| s.density * s.specific_energy(GAMMA);
        let m0 = h * (l.density + r.density);
        let (p0, e0) = (l.pressure - r.pressure, h * (e(l) + e(r)));
        assert!(((mass - m0) / m0).abs() < 1e-6, "mass {mass} vs {m0}");
        let ok = ((momentum - p0) / p0).abs() < 1e-6;
        assert!(ok, "momentum {momentum} vs {p0}");
        assert!(((energy - e0) / e0).abs() < 1e-6, "energy {energy} vs {e0}");
    }
}

#[test]
fn sod_shock_satisfies_rankine_hugoniot() {
    let (l, r) = sod();
    let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
    let s = rp.wave_speed_bounds().1;
    assert!((s - 1.75216).abs() < 5e-6, "Sod shock speed {s}");
    let (behind, ahead) = (rp.sample(s - 1e-9), rp.sample(s + 1e-9));
    assert_eq!(ahead, r);
    assert!(behind.pressure > 2.0 * ahead.pressure);
    // Mass, momentum and energy fluxes in the shock frame.
    let flux = |q: FluidState| {
        let w = q.velocity - s;
        let h = q.specific_energy(GAMMA) + q.pressure / q.density;
        let m = q.density * w;
        [m, m * w + q.pressure, m * (h + 0.5 * w * w)]
    };
    for (a, b) in flux(behind).into_iter().zip(flux(ahead)) {
        assert!((a - b).abs() < 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
    }
}

#[test]
fn rarefaction_fan_is_continuous_at_head_and_tail() {
    let (l, r) = sod();
    let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
    let Wave::Rarefaction { head, tail } = rp.left.wave else {
        panic!("Sod has a left rarefaction")
    };
    assert!((head + GAMMA.sqrt()).abs() < 1e-15);
    assert!(diff(rp.sample(head + 1e-9), l) < 1e-6);
    assert!(diff(rp.sample(tail - 1e-9), rp.sample(tail + 1e-9)) < 1e-6);
    assert!((rp.sample(tail + 1e-9).density - rp.star_density_left()).abs() < 1e-12);
    // Test 2 is symmetric: two mirror-image rarefactions.
    let rp2 = ExactRiemann::new(st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4), GAMMA).unwrap();
    for xi in [0.3, 1.0, 2.5] {
        assert!(diff(rp2.sample(xi), rp2.sample(-xi).mirrored()) < 1e-12);
    }
}

#[test]
fn double_rarefaction_matches_closed_form_up_to_near_vacuum() {
    // Symmetric two-rarefaction: p* = p (1 - (gamma-1) du / (4 c))^(2 gamma / (gamma-1)).
    let c = GAMMA.sqrt();
    for du in [4.0, 11.0, 11.8] {
        let rp = ExactRiemann::new(st(1.0, -du / 2.0, 1.0), st(1.0, du / 2.0, 1.0), GAMMA);
        let rp = rp.unwrap();
        let want = (1.0 - (GAMMA - 1.0) * du / (4.0 * c)).powf(2.0 * GAMMA / (GAMMA - 1.0));
        let p = rp.star_pressure();
        assert!(((p - want) / want).abs() < 1e-9, "du = {du}: {p} vs {want}");
        assert!(rp.star_velocity().abs() < 1e-12);
    }
}

#[test]
fn vacuum_generating_states_are_rejected() {
    match ExactRiemann::new(st(1.0, -20.0, 1.0), st(1.0, 20.0, 1.0), GAMMA) {
        Err(RiemannError::Vacuum {
            critical_velocity_jump: c,
            velocity_jump: j,
        }) => {
            assert!((c - 10.0 * GAMMA.sqrt()).abs() < 1e-12);
            assert_eq!(j, 40.0);
        }
        other => panic!("expected vacuum, got {other:?}"),
    }
}

#[test]
fn invalid_inputs_give_errors() {
    let (l, r) = sod();
    let (nan, inf) = (f64::NAN, f64::INFINITY);
    #[rustfmt::skip]
    let cases = [
        ((st(0.0, 0.0, 1.0), r, GAMMA), "left density"),
        ((st(inf, 0.0, 1.0), r, GAMMA), "left density"),
        ((l, st(0.125, nan, 0.1), GAMMA), "right velocity"),
        ((l, st(0.125, 0.0, -0.1), GAMMA), "right pressure"),
        ((l, r, 1.0), "gamma"),
        ((l, r, nan), "gamma"),
    ];
    for ((left, right, gamma), want) in cases {
        match ExactRiemann::new(left, right, gamma) {
            Err(RiemannError::InvalidInput { name, .. }) => assert_eq!(name, want),
            other => panic!("expected invalid {want}, got {other:?}"),
        }
    }
    let err = PeriodicTube::new(1.0, 1.0, l, r, GAMMA).unwrap_err();
    let msg = "invalid interface = 1: must be inside (0, length)";
    assert_eq!(err.to_string(), msg);
    assert!(PeriodicTube::new(f64::NAN, 0.5, l, r, GAMMA).is_err());
    let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
    let name_of = |res: Result<FluidState, RiemannError>| match res {
        Err(RiemannError::InvalidInput { name, .. }) => name,
        _ => "",
    };
    assert_eq!(name_of(tube.sample(f64::NAN, 0.0)), "position");
    assert_eq!(name_of(tube.sample(0.1, -1e-3)), "time");
    assert_eq!(name_of(tube.sample(0.1, f64::NAN)), "time");
}

#[test]
fn sod_tube_validity_and_superposition() {
    let (l, r) = sod();
    let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
    let tv = tube.validity_time();
    assert!((tv - 0.14268).abs() < 5e-6, "validity {tv}");
    match tube.sample(0.3, 0.2) {
        Err(e @ RiemannError::BeyondValidity { .. }) => {
            let want = RiemannError::BeyondValidity {
                time: 0.2,
                validity_time: tv,
            };
            assert_eq!(e, want);
            let msg = e.to_string();
            assert!(msg.contains("0.2 ") && msg.contains("0.14268"), "{msg}");
        }
        other => panic!("expected BeyondValidity, got {other:?}"),
    }
    assert_eq!(tube.sample(0.0, 0.0), Ok(l));
    assert_eq!(tube.sample(0.5, 0.0), Ok(r));
    assert_eq!(tube.sample(-0.25, 0.0), Ok(r));
    for x in [0.03, 0.31, 0.52, 0.77, 0.99] {
        let a = tube.sample(x, 0.1).unwrap();
        assert!(diff(a, tube.sample(x + 1.0, 0.1).unwrap()) < 1e-9);
        assert!(diff(a, tube.sample(x - 3.0, 0.1).unwrap()) < 1e-9);
    }
    assert_eq!(tube.sample(0.25, 0.01), Ok(l));
    assert_eq!(tube.sample(0.75, 0.01), Ok(r));
    let fan_a = ExactRiemann::new(l, r, GAMMA).unwrap();
    let fan_b = ExactRiemann::new(r, l, GAMMA).unwrap();
    let t = 0.05;
    // (x, xi of x in its fan, fan): just right of 0 in B's star region (B's rarefaction
    // spans xi in [0.0702, 1.1832]), inside B's rarefaction, just left of L between B's
    // shock and contact, and inside A's rarefaction.
    let probes = [
        (1e-3, 0.02, fan_b),
        (0.03, 0.6, fan_b),
        (-0.08, -1.6, fan_b),
    ];
    for (x, xi, fan) in probes.into_iter().chain([(0.47, -0.6, fan_a)]) {
        let (got, want) = (tube.sample(x, t).unwrap(), fan.sample(xi));
        assert!(diff(got, want) < 1e-12, "x = {x}: {got:?} vs {want:?}");
    }
    assert!(
        diff(fan_b.sample(0.6), fan_b.sample(0.5)) > 1e-3,
        "probe is inside the fan"
    );
    // Off-centre interface: the left rarefaction heads (speed c_L each way) meet first.
    let off = PeriodicTube::new(1.0, 0.3, l, r, GAMMA).unwrap();
    let expect = 0.3 / (2.0 * GAMMA.sqrt());
    assert!((off.validity_time() - expect).abs() < 1e-12);
}

#[test]
fn supersonic_contact_is_advected_around_the_tube() {
    // Pure contact moving at u = 5 (faster than sound): exact solution is rho0(x - u t).
    let (l, r) = (st(1.0, 5.0, 1.0), st(0.5, 5.0, 1.0));
    let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
    let t = 0.1;
    assert!(tube.validity_time() > t);
    for x in [0.1, 0.45, 0.52, 0.7, 0.98, 1.3] {
        let shifted = (x - 5.0 * t).rem_euclid(1.0);
        let want = if shifted < 0.5 { l } else { r };
        assert!(diff(tube.sample(x, t).unwrap(), want) < 1e-9, "x = {x}");
    }
}
