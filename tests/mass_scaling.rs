//! `*Fixed Mass Scaling` and `*Variable Mass Scaling` with ABAQUS's meaning: the target
//! increment reached, the mass added (closed forms), the wave speed of a scaled bar, the
//! energy balance, the deck's errors and its round trip through the writer.

mod common;
use common::*;
use railfe::engine::time_increment;
use railfe::steps::mass_scaling;

const RHO: f64 = 7800.0;
/// The two cubes' sides (m): a model of a normal element and a small one.
const BIG: f64 = 0.1;
const SMALL: f64 = 0.02;

/// Two free steel cubes, BIG (element 1, elset BIG) and SMALL (element 2, elset SMALL),
/// side by side; `scaling` goes into the step.
fn cubes(scaling: &str) -> String {
    let mut nodes = String::new();
    for (c, (h, x0)) in [(BIG, 0.0), (SMALL, 1.0)].iter().enumerate() {
        for (i, (x, y, z)) in [
            (0.0, 0.0, 0.0),
            (1.0, 0.0, 0.0),
            (1.0, 1.0, 0.0),
            (0.0, 1.0, 0.0),
            (0.0, 0.0, 1.0),
            (1.0, 0.0, 1.0),
            (1.0, 1.0, 1.0),
            (0.0, 1.0, 1.0),
        ]
        .iter()
        .enumerate()
        {
            nodes += &format!("{}, {}, {}, {}\n", 8 * c + i + 1, x0 + h * x, h * y, h * z);
        }
    }
    format!(
        "*Heading\ncubes\n*Node\n{nodes}*Element, type=C3D8R, elset=BIG\n1, 1, 2, 3, 4, 5, 6, 7, 8\n\
         *Element, type=C3D8R, elset=SMALL\n2, 9, 10, 11, 12, 13, 14, 15, 16\n\
         *Elset, elset=ALL\nBIG, SMALL\n\
         *Solid Section, elset=ALL, material=STEEL\n*Material, name=STEEL\n*Density\n{RHO}\n\
         *Elastic\n2.1e11, 0.3\n*Step\n*Dynamic, Explicit\n, 1e-5\n{scaling}*End Step\n"
    )
}

/// Each element's stable increment (element 0 is BIG, 1 SMALL) after the first step's
/// mass scaling, the factors, and the added mass (kg).
fn scaled(deck: &str) -> ([f64; 2], [f64; 2], f64) {
    let model = railfe::deck::reader::read_str(deck, "cubes.inp").unwrap();
    let (engine, mut state) = railfe::engine::prepare(&model).unwrap();
    let step = &model.steps[0];
    let report = mass_scaling::start_step(&engine, &mut state, step);
    let bulk = step.explicit.bulk_viscosity;
    let mut dt = [0.0; 2];
    for (e, d) in time_increment::smallest(&engine, &state, bulk, 2) {
        dt[e] = d;
    }
    let f = &state.mass_scaling.factor;
    let factors = if f.is_empty() { [1.0; 2] } else { [f[0], f[1]] };
    assert!((report.added - mass_scaling::added_now(&engine, &state)).abs() < 1e-12);
    (dt, factors, report.added)
}

#[track_caller]
fn close(a: f64, b: f64, rel: f64) {
    assert!((a - b).abs() <= rel * b.abs(), "{a} vs {b}");
}

/// The unscaled increments: the same cube shape, so the increment is proportional to the
/// side (at rest the bulk viscosity's factor is shape-free): SMALL / BIG = 0.2.
fn unscaled() -> [f64; 2] {
    let (dt, f, added) = scaled(&cubes(""));
    assert_eq!((f, added), ([1.0; 2], 0.0));
    close(dt[1] / dt[0], SMALL / BIG, 1e-12);
    dt
}

#[test]
fn below_min_brings_the_small_element_to_the_target_and_adds_its_closed_form_mass() {
    let dt0 = unscaled();
    let target = dt0[0];
    let (dt, f, added) = scaled(&cubes(&format!(
        "*Fixed Mass Scaling, dt={target:e}, type=BELOW MIN\n"
    )));
    // f = (target / dt_small)^2 = (BIG / SMALL)^2 = 25 on the small cube only; the big one
    // is at the target already. Rounding: a few eps of the dt ratio.
    close(f[1], 25.0, 1e-12);
    assert_eq!(f[0], 1.0);
    close(dt[1], target, 1e-12);
    close(dt[0], target, 1e-15);
    // Added: (25 - 1) rho h^3 = 24 x 7800 x 8e-6 = 1.4976 kg.
    close(added, 24.0 * RHO * SMALL.powi(3), 1e-12);
}

#[test]
fn uniform_scales_the_whole_set_by_its_smallest_elements_factor() {
    let dt0 = unscaled();
    let target = 2.0 * dt0[0];
    let (dt, f, added) = scaled(&cubes(&format!(
        "*Fixed Mass Scaling, dt={target:e}, type=UNIFORM\n"
    )));
    // (2 BIG / SMALL)^2 = 100 for both: the small cube reaches the target, the big one 10x.
    close(f[0], 100.0, 1e-12);
    close(f[1], 100.0, 1e-12);
    close(dt[1], target, 1e-12);
    close(dt[0], 5.0 * target, 1e-12);
    close(added, 99.0 * RHO * (BIG.powi(3) + SMALL.powi(3)), 1e-12);
}

#[test]
fn set_equal_dt_scales_every_element_up_or_down_and_factor_comes_first() {
    let dt0 = unscaled();
    let target = 0.5 * dt0[0];
    let (dt, f, _) = scaled(&cubes(&format!(
        "*Fixed Mass Scaling, dt={target:e}, type=SET EQUAL DT\n"
    )));
    // The big cube's mass lowered to 1/4, the small one's raised by (2.5)^2 = 6.25.
    close(f[0], 0.25, 1e-12);
    close(f[1], 6.25, 1e-12);
    close(dt[0], target, 1e-12);
    close(dt[1], target, 1e-12);
    // factor=4 first (increments x2), then BELOW MIN to dt0[0]: the small cube
    // (0.4 dt0[0] after the factor) needs (1 / 0.4)^2 = 6.25 more, 25 in all.
    let (dt, f, _) = scaled(&cubes(&format!(
        "*Fixed Mass Scaling, factor=4., dt={:e}\n",
        dt0[0]
    )));
    close(f[0], 4.0, 1e-15);
    close(f[1], 25.0, 1e-12);
    close(dt[0], 2.0 * dt0[0], 1e-12);
    close(dt[1], dt0[0], 1e-12);
}

#[test]
fn an_elset_limits_the_scaling_and_a_step_without_definitions_inherits_them() {
    let dt0 = unscaled();
    let (_, f, _) = scaled(&cubes("*Fixed Mass Scaling, factor=9., elset=SMALL\n"));
    assert_eq!(f, [1.0, 9.0]);
    // Variable scaling at the step start is the fixed one's on the reference geometry.
    let (dt, f, _) = scaled(&cubes(&format!(
        "*Variable Mass Scaling, dt={:e}, frequency=10\n",
        dt0[0]
    )));
    close(f[1], 25.0, 1e-12);
    close(dt[1], dt0[0], 1e-12);
    // The second step defines nothing: it carries the first step's definitions.
    let two = cubes("*Fixed Mass Scaling, factor=9., elset=SMALL\n")
        + "*Step\n*Dynamic, Explicit\n, 1e-5\n*End Step\n";
    let model = railfe::deck::reader::read_str(&two, "cubes.inp").unwrap();
    assert_eq!(model.steps[1].mass_scaling, model.steps[0].mass_scaling);
    // And the writer gives it back.
    let text = railfe::deck::writer::write(&model).unwrap();
    let back = railfe::deck::reader::read_str(&text, "back.inp").unwrap();
    for (a, b) in back.steps.iter().zip(&model.steps) {
        assert_eq!(a.mass_scaling.len(), b.mass_scaling.len(), "{text}");
        for (x, y) in a.mass_scaling.iter().zip(&b.mass_scaling) {
            assert_eq!(
                (x.factor, x.dt, x.kind, &x.elements),
                (y.factor, y.dt, y.kind, &y.elements)
            );
        }
    }
}

#[test]
fn bad_definitions_are_refused_with_their_line() {
    for (scaling, fragment) in [
        ("*Fixed Mass Scaling\n", "needs factor= or dt="),
        (
            "*Fixed Mass Scaling, factor=-2.\n",
            "factor=-2: must be a finite value > 0",
        ),
        (
            "*Variable Mass Scaling, dt=1e-6\n",
            "needs frequency=N or number interval=N",
        ),
        ("*Variable Mass Scaling, frequency=5\n", "needs dt="),
        (
            "*Fixed Mass Scaling, factor=2., type=UNIFORM\n",
            "type= needs dt=",
        ),
        ("*Fixed Mass Scaling, factor=2., elset=NOSUCH\n", "NOSUCH"),
    ] {
        let deck = cubes(scaling);
        let line = deck
            .lines()
            .position(|l| l.starts_with("*Fixed") || l.starts_with("*Variable"))
            .unwrap()
            + 1;
        let e = railfe::deck::reader::read_str(&deck, "cubes.inp").unwrap_err();
        assert_eq!(e.origin.line, line, "{e}");
        assert!(e.message.contains(fragment), "{e}");
    }
}

/// A 1 m steel bar of 50 C3D8R elements (0.02 m square), pushed at z = 0 by a smooth
/// 2 m/s pulse; the free end's velocity history.
fn bar_front_arrival(scaling: &str) -> (f64, f64) {
    let dir = out_dir(&format!("mass_scaling_bar_{}", scaling.len()));
    let mut deck = railfe::mesh::block::hex_block("C3D8R", [1, 1, 50], [0.02, 0.02, 1.0]);
    deck = format!(
        "*Heading\nbar\n{deck}*Solid Section, elset=ALL, material=M\n*Material, name=M\n*Density\n{RHO}\n*Elastic\n2.1e11, 0.3\n\
         *Amplitude, name=PULSE, definition=SMOOTH STEP\n0., 0., 1e-5, 1.\n\
         *Step\n*Dynamic, Explicit\n, 8e-4\n{scaling}\
         *Boundary, type=VELOCITY, amplitude=PULSE\nZ0, 3, 3, 2.0\n\
         *Output, history, frequency=1\n*Node Output, nset=Z1, reduce=MEAN\nV3\n*Energy Output\nALLKE, ETOTAL, ALLWK\n*End Step\n"
    );
    let model = railfe::deck::reader::read_str(&deck, "bar.inp").unwrap();
    let mut opts = railfe::run::RunOptions::new(dir.clone(), "bar");
    opts.quiet = true;
    let out = railfe::run::run(model, &opts).unwrap();
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let v = h.column("V3:mean(Z1)");
    let t = h.column("time");
    // The free end reaches twice the driven velocity (the reflection doubles it); the
    // front arrives when it passes the driven velocity, half of that.
    let k = v.iter().position(|&x| x > 2.0).expect("the front arrives");
    let arrival = t[k - 1] + (2.0 - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]);
    let wk = h.column("ALLWK");
    let et = h.column("ETOTAL");
    let err = et.iter().map(|e| e.abs()).fold(0.0, f64::max)
        / wk.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    (arrival, err)
}

#[test]
fn a_wave_in_a_mass_scaled_bar_travels_at_the_scaled_wave_speed() {
    // factor=4 halves the bar wave speed sqrt(E / rho) = 5189 m/s: the front reaches the
    // far end L / c = 192.7 us later than in the unscaled bar (both fronts start with the
    // same 10 us pulse rise, so the difference is the extra travel time).
    let (t1, e1) = bar_front_arrival("");
    let (t4, e4) = bar_front_arrival("*Fixed Mass Scaling, factor=4.\n");
    let c = (2.1e11f64 / RHO).sqrt();
    println!(
        "front at the free end: {t1:.4e} s unscaled, {t4:.4e} s scaled, difference {:.4e} s vs L / c = {:.4e} s; energy error {e1:.2e}, {e4:.2e}",
        t4 - t1,
        1.0 / c
    );
    // 3 %: the discrete bar's front is spread over a few elements (2 cm each, 4 us at c)
    // and the Poisson effect of a 2 cm bar slows it slightly; both shift the two fronts
    // alike, so their difference is within a few elements' travel of L / c.
    close(t4 - t1, 1.0 / c, 0.03);
    // The scaled bar's energy balances as well as the unscaled one (ETOTAL against ALLWK).
    assert!(e1 < 0.01 && e4 < 0.01, "{e1} {e4}");
}

#[test]
fn mass_added_to_moving_nodes_brings_its_kinetic_energy_as_work() {
    // Both cubes move at 1.5 m/s when factor=4 quadruples their mass at the step start:
    // the kinetic energy is 4 x 1/2 m v^2, and the energy it gained is booked as work, so
    // ETOTAL = ALLKE + ALLIE - ALLWK stays at zero (no loads, no strain).
    let dir = out_dir("mass_scaling_moving");
    let deck = cubes("*Fixed Mass Scaling, factor=4.\n*Output, history, frequency=1\n*Energy Output\nALLKE, ALLWK, ETOTAL\n")
        .replace("*Step\n", "*Initial Conditions, type=VELOCITY\nALL, 1, 1.5\n*Step\n");
    let deck = deck.replace(
        "*Elset, elset=ALL\nBIG, SMALL\n",
        "*Elset, elset=ALL\nBIG, SMALL\n*Nset, nset=ALL, generate\n1, 16, 1\n",
    );
    let model = railfe::deck::reader::read_str(&deck, "moving.inp").unwrap();
    let mut opts = railfe::run::RunOptions::new(dir.clone(), "moving");
    opts.quiet = true;
    let out = railfe::run::run(model, &opts).unwrap();
    let h = Table::read(&dir.join("history.csv"));
    let m = RHO * (BIG.powi(3) + SMALL.powi(3));
    let ke = 4.0 * 0.5 * m * 1.5 * 1.5;
    close(h.column("ALLKE")[0], ke, 1e-12);
    close(h.column("ALLWK")[0], 3.0 * 0.5 * m * 1.5 * 1.5, 1e-12);
    for e in h.column("ETOTAL") {
        close(e, 0.5 * m * 1.5 * 1.5, 1e-9);
    }
    // The summary reports the added mass: 3 m.
    close(out.summary.steps[0].added_mass_kg, 3.0 * m, 1e-12);
}

#[test]
fn variable_mass_scaling_holds_the_target_as_the_element_shortens() {
    // A soft 0.1 m cube (E = 210 MPa, rho = 1600) squeezed by 30 % at 1 m/s: its stable
    // increment falls with its height. Variable mass scaling to the starting estimate,
    // recomputed every increment, keeps the run's increment at 0.9 of it; without it the
    // increment falls with the height.
    let run = |scaling: &str| {
        let dir = out_dir(&format!("mass_scaling_squeeze_{}", scaling.len()));
        let deck = format!(
            "*Heading\nsqueeze\n{}*Solid Section, elset=ALL, material=M\n*Material, name=M\n*Density\n1600.\n*Elastic\n2.1e8, 0.3\n\
             *Step\n*Dynamic, Explicit\n, 0.03\n{scaling}*Boundary\nZ0, ENCASTRE\n*Boundary, type=VELOCITY\nZ1, 3, 3, -1.0\n*End Step\n",
            railfe::mesh::block::hex_block("C3D8R", [1, 1, 1], [0.1, 0.1, 0.1])
        );
        let model = railfe::deck::reader::read_str(&deck, "squeeze.inp").unwrap();
        let (engine, state) = railfe::engine::prepare(&model).unwrap();
        let dt0 = time_increment::elements(&engine, &state, (0.06, 1.2), true, 0.0).dt;
        let mut opts = railfe::run::RunOptions::new(dir, "squeeze");
        opts.quiet = true;
        let out = railfe::run::run(model, &opts).unwrap();
        assert!(out.aborted.is_none());
        let s = &out.summary.steps[0];
        (dt0, s.increments, s.dt_max, s.added_mass_kg)
    };
    let (dt0, plain, _, none) = run("");
    assert_eq!(none, 0.0);
    let (_, held, dt_max, added) = run(&format!(
        "*Variable Mass Scaling, dt={dt0:e}, frequency=1\n"
    ));
    println!("dt0 {dt0:e}: {plain} increments unscaled, {held} held (dt max {dt_max:e}), {added} kg added");
    // Held: every increment 0.9 dt0 (to rounding), so the step takes 0.03 / (0.9 dt0) of
    // them, the last one shorter.
    close(dt_max, 0.9 * dt0, 1e-9);
    assert_eq!(held, (0.03 / (0.9 * dt0)).ceil() as u64);
    // Unscaled, the increment follows the shrinking height: the mean of 1 / h over a
    // squeeze from 1 to 0.7 is 1.19, so about 19 % more increments (measured 258 vs 218);
    // at least 10 % more.
    assert!(plain as f64 > 1.1 * held as f64, "{plain} vs {held}");
    // The mass that holds it grows as the cube shortens: at 70 % of the height, about
    // 1 / 0.7^2 - 1 = 1.04 times the cube's 1.6 kg (the bulging and the bulk viscosity
    // move it; a factor of 2 either way is the bracket).
    assert!(added > 0.5 * 1.6 && added < 2.0 * 1.6, "{added}");
}
