//! A bolted lap joint: two plates clamped by one pretensioned bolt, then sheared.

mod common;
use common::*;

/// A steel plate of 2 x 2 x 1 C3D8R over 0.1 x 0.1 m, thickness `t`, from height `z0`;
/// node labels `offset + 1 + i + 3 (j + 3 k)`, element labels `offset + 1..4`.
fn plate(z0: f64, t: f64, offset: usize, elset: &str) -> String {
    let id = |i: usize, j: usize, k: usize| offset + 1 + i + 3 * (j + 3 * k);
    let mut s = String::from("*Node\n");
    for k in 0..2 {
        for j in 0..3 {
            for i in 0..3 {
                s += &format!(
                    "{}, {:e}, {:e}, {:e}\n",
                    id(i, j, k),
                    0.05 * i as f64,
                    0.05 * j as f64,
                    z0 + t * k as f64
                );
            }
        }
    }
    s += &format!("*Element, type=C3D8R, elset={elset}\n");
    let mut e = offset + 1;
    for j in 0..2 {
        for i in 0..2 {
            let c = [
                id(i, j, 0),
                id(i + 1, j, 0),
                id(i + 1, j + 1, 0),
                id(i, j + 1, 0),
                id(i, j, 1),
                id(i + 1, j, 1),
                id(i + 1, j + 1, 1),
                id(i, j + 1, 1),
            ];
            s += &format!("{e}, {}\n", c.map(|x| x.to_string()).join(", "));
            e += 1;
        }
    }
    s
}

#[test]
fn a_pretensioned_bolt_clamps_two_plates_which_then_carry_mu_times_the_preload_by_friction() {
    // Lower plate z 0..0.01 m (bottom held), upper plate z 0.01..0.02 m, one SPRINGA bolt
    // (1e9 N/m) from the lower plate's bottom centre to the upper plate's top centre,
    // pretensioned to P = 10 kN in step 1 (smooth step over 1 ms) (the value 004_37149efc4ce04698.txt computes as
    // P = T / (K D) is 200 kN for its M24 bolts; 10 kN suits these small plates). Contact
    // between the plates with mu = 0.3. Step 2 holds the bolt length and pulls the upper
    // plate along x with a load ramped linearly to 2 mu P over 20 ms.
    let p = 1e4;
    let mu = 0.3;
    let deck = format!(
        "*Heading\nbolted lap joint\n{}{}*Element, type=SPRINGA, elset=BOLT\n500, 5, 114\n*Spring, elset=BOLT\n1e9\n*Nset, nset=LOWER-BOTTOM, generate\n1, 9, 1\n*Nset, nset=UPPER-BOTTOM, generate\n101, 109, 1\n*Nset, nset=UPPER, generate\n101, 118, 1\n*Elset, elset=LOWER-TOP-ELEMENTS\n1, 2, 3, 4\n*Surface, name=LOWER-TOP, type=ELEMENT\nLOWER-TOP-ELEMENTS, S2\n*Surface, name=UPPER-FACE, type=NODE\nUPPER-BOTTOM\n*Surface Interaction, name=FAYING\n*Friction\n{mu}\n*Surface Behavior, pressure-overclosure=HARD\n*Contact Pair, interaction=FAYING, cpset=FAYING\nUPPER-FACE, LOWER-TOP\n*Solid Section, elset=LOWER, material=STEEL\n*Solid Section, elset=UPPER, material=STEEL\n{STEEL}*Amplitude, name=PULL\n0, 0, 0.02, 1\n*Amplitude, name=PRE, definition=SMOOTH STEP\n0, 0, 1e-3, 1\n*Boundary\nLOWER-BOTTOM, ENCASTRE\nUPPER, 2, 2\n*Step, name=preload\n*Dynamic, Explicit\n, 2e-3\n*Bolt Load, name=B1, elset=BOLT, amplitude=PRE\n{p}\n*Output, history, frequency=1\n*Element Output, elset=BOLT\nS11\n*Node Output, nset=UPPER, reduce=MEAN\nU1, V1\n*Contact Output, cpset=FAYING\nCFN, CFS\n*Energy Output\n*End Step\n*Step, name=shear\n*Dynamic, Explicit\n, 0.02\n*Bolt Load, name=B1, elset=BOLT, fix\n*Cload, amplitude=PULL\nUPPER, 1, {:e}\n*End Step\n",
        plate(0.0, 0.01, 0, "LOWER"),
        plate(0.01, 0.01, 100, "UPPER"),
        2.0 * mu * p / 18.0
    );
    let dir = out_dir("bolted_joint");
    let out = run_deck(&deck, &dir, "bolt", 1);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let bolt = h.column("S11:E500");
    let cfn = h.column("CFN:FAYING");
    // After the pretension step the bolt carries P exactly (the pretension holds it there).
    let end1 = t.iter().position(|&x| x >= 2e-3).unwrap();
    assert!(
        ((bolt[end1] - p) / p).abs() < 1e-6,
        "bolt force {}",
        bolt[end1]
    );
    // The contact carries the preload: the time average of CFN over the second half of the
    // step (the plates vibrate on their contact springs) equals P within 1 % (issue 4).
    let window: Vec<usize> = (1..=end1).filter(|&i| t[i] >= 1e-3).collect();
    let span = t[window[window.len() - 1]] - t[window[0]];
    let mean_n = window
        .windows(2)
        .map(|w| 0.5 * (cfn[w[0]] + cfn[w[1]]) * (t[w[1]] - t[w[0]]))
        .sum::<f64>()
        / span;
    assert!(
        ((mean_n - p) / p).abs() < 0.01,
        "contact force {mean_n} vs preload {p}"
    );
    // Shear: the friction carries the pull while the plates stick (CFS = the applied load,
    // within 2 %, at 5 and 8 ms into the ramp), and the plate slides once the pull reaches
    // mu times the normal force (Coulomb), within 3 %. The normal force at slip is the bolt's
    // tension then: its length is held, and the plates' vibration after the sudden
    // pretension leaves it a few percent above P (checked: within 10 % of mu P).
    let pull = |time: f64| 2.0 * mu * p * ((time - 2e-3) / 0.02).clamp(0.0, 1.0);
    let cfs = h.column("CFS:FAYING");
    for target in [7e-3, 10e-3] {
        let i = t.iter().position(|&x| x >= target).unwrap();
        assert!(
            ((cfs[i] - pull(t[i])) / pull(t[i])).abs() < 0.02,
            "at {} s friction {} vs pull {}",
            t[i],
            cfs[i],
            pull(t[i])
        );
    }
    // Slip onset: the friction force reaches the Coulomb limit mu CFN (within 1 %), looked
    // for from 1000 increments (about 1.2 ms) into the step, once the vibration left by the
    // sudden pretension has calmed.
    let onset = (end1 + 1000..t.len())
        .find(|&i| cfs[i] >= 0.99 * mu * cfn[i])
        .expect("the friction never reached its limit");
    let limit = mu * cfn[onset];
    assert!(
        ((pull(t[onset]) - limit) / limit).abs() < 0.03,
        "slip at a pull of {} N, mu N = {limit} N",
        pull(t[onset])
    );
    assert!(
        ((pull(t[onset]) - mu * p) / (mu * p)).abs() < 0.1,
        "slip at a pull of {} N, mu P = {} N",
        pull(t[onset]),
        mu * p
    );
}

/// The lap joint of the SPRINGA test with the bolt as two B31 elements (an M24 shank,
/// radius 12 mm) from the lower plate's bottom centre (node 5) through a free node 601 at
/// the faying plane to the upper plate's top centre (node 114). The lower plate is pinned
/// (not clamped), so both bolt ends turn freely: when the upper plate slides the bolt
/// swings as a link and does not bend, as a bolt in a clearance hole, so the shear is
/// carried by friction alone. `preload` and `hold` are the bolt keywords of the two steps;
/// `extra` is added to the model data.
fn beam_bolt_deck(extra: &str, preload: &str, hold: &str, mu: f64, p: f64) -> String {
    format!(
        "*Heading\nbolted lap joint, beam bolt\n{}{}*Node\n601, 0.05, 0.05, 0.01\n*Element, type=B31, elset=BOLT\n500, 5, 601\n501, 601, 114\n*Elset, elset=BOLT-SECTION\n500\n*Beam Section, elset=BOLT, material=STEEL, section=CIRC\n0.012\n1., 0., 0.\n{extra}*Nset, nset=LOWER-BOTTOM, generate\n1, 9, 1\n*Nset, nset=UPPER-BOTTOM, generate\n101, 109, 1\n*Nset, nset=UPPER, generate\n101, 118, 1\n*Elset, elset=LOWER-TOP-ELEMENTS\n1, 2, 3, 4\n*Surface, name=LOWER-TOP, type=ELEMENT\nLOWER-TOP-ELEMENTS, S2\n*Surface, name=UPPER-FACE, type=NODE\nUPPER-BOTTOM\n*Surface Interaction, name=FAYING\n*Friction\n{mu}\n*Surface Behavior, pressure-overclosure=HARD\n*Contact Pair, interaction=FAYING, cpset=FAYING\nUPPER-FACE, LOWER-TOP\n*Solid Section, elset=LOWER, material=STEEL\n*Solid Section, elset=UPPER, material=STEEL\n{STEEL}*Amplitude, name=PULL\n0, 0, 0.02, 1\n*Amplitude, name=PRE, definition=SMOOTH STEP\n0, 0, 1e-3, 1\n*Boundary\nLOWER-BOTTOM, PINNED\nUPPER, 2, 2\n*Step, name=preload\n*Dynamic, Explicit\n, 2e-3\n{preload}*Output, history, frequency=1\n*Element Output, elset=BOLT\nS11\n*Contact Output, cpset=FAYING\nCFN, CFS\n*Energy Output\n*End Step\n*Step, name=shear\n*Dynamic, Explicit\n, 0.02\n{hold}*Cload, amplitude=PULL\nUPPER, 1, {:e}\n*End Step\n",
        plate(0.0, 0.01, 0, "LOWER"),
        plate(0.01, 0.01, 100, "UPPER"),
        2.0 * mu * p / 18.0
    )
}

/// What a beam-bolt lap joint run shows: the bolt force and mean contact force at the end
/// of the pretension step, the bolt force while the plates stick, the pull at slip onset
/// and mu N then.
struct BeamBoltRun {
    bolt_end1: f64,
    mean_cfn: f64,
    bolt_sticking: Vec<f64>,
    pull_at_slip: f64,
    limit_at_slip: f64,
    energy_error: f64,
}

fn run_beam_bolt(name: &str, deck: &str, mu: f64, p: f64) -> BeamBoltRun {
    let dir = out_dir(name);
    let out = run_deck(deck, &dir, "bolt", 1);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    // The bolt is in pure tension (its ends turn freely), so S11 = N / A all over the
    // section: the bolt force is S11 A.
    let area = std::f64::consts::PI * 0.012f64.powi(2);
    let bolt: Vec<f64> = h.column("S11:E500").iter().map(|s| s * area).collect();
    let cfn = h.column("CFN:FAYING");
    let cfs = h.column("CFS:FAYING");
    let end1 = t.iter().position(|&x| x >= 2e-3).unwrap();
    let window: Vec<usize> = (1..=end1).filter(|&i| t[i] >= 1e-3).collect();
    let span = t[window[window.len() - 1]] - t[window[0]];
    let mean_cfn = window
        .windows(2)
        .map(|w| 0.5 * (cfn[w[0]] + cfn[w[1]]) * (t[w[1]] - t[w[0]]))
        .sum::<f64>()
        / span;
    let pull = |time: f64| 2.0 * mu * p * ((time - 2e-3) / 0.02).clamp(0.0, 1.0);
    let bolt_sticking = [7e-3, 10e-3]
        .iter()
        .map(|&target| bolt[t.iter().position(|&x| x >= target).unwrap()])
        .collect();
    let onset = (end1 + 1000..t.len())
        .find(|&i| cfs[i] >= 0.99 * mu * cfn[i])
        .expect("the friction never reached its limit");
    BeamBoltRun {
        bolt_end1: bolt[end1],
        mean_cfn,
        bolt_sticking,
        pull_at_slip: pull(t[onset]),
        limit_at_slip: mu * cfn[onset],
        energy_error: out.summary.max_energy_error,
    }
}

/// The checks both ways of loading a beam bolt must pass (issue 4, "Bolted lap joint").
fn check_beam_bolt(r: &BeamBoltRun, mu: f64, p: f64) {
    // The pretension section holds the axial force at P exactly (set, not controlled);
    // S11 is read at the section's most stressed point, which also feels the slight
    // bending the plates' vibration puts in the bolt (here 6e-6 of P): 1e-4.
    assert!(
        ((r.bolt_end1 - p) / p).abs() < 1e-4,
        "bolt force {} vs preload {p}",
        r.bolt_end1
    );
    // The contact carries the preload: mean CFN over the second half of the step within
    // 1 % of P (issue 4).
    assert!(
        ((r.mean_cfn - p) / p).abs() < 0.01,
        "contact force {} vs preload {p}",
        r.mean_cfn
    );
    // After fix the bolt is elastic; a shear load does not stretch it (it swings without
    // bending), so while the plates stick it keeps the preload within 1 % (issue 4).
    for &f in &r.bolt_sticking {
        assert!(
            ((f - p) / p).abs() < 0.01,
            "bolt force {f} while sticking, preload {p}"
        );
    }
    // Coulomb: the plate slides once the pull reaches mu N (within 3 %, as in the SPRINGA
    // test), and N is then the preload, so the capacity is mu P within 3 % (issue 4).
    assert!(
        ((r.pull_at_slip - r.limit_at_slip) / r.limit_at_slip).abs() < 0.03,
        "slip at a pull of {} N, mu N = {} N",
        r.pull_at_slip,
        r.limit_at_slip
    );
    assert!(
        ((r.pull_at_slip - mu * p) / (mu * p)).abs() < 0.03,
        "slip at a pull of {} N, mu P = {} N",
        r.pull_at_slip,
        mu * p
    );
    // Energy balance below 1 % (issue 4); the tensioning device's work is in ALLWK.
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}

/// 004_37149efc4ce04698.txt: P = T / (K D) = 1050 N m / (0.22 x 0.024 m) = 198.9 kN.
const M24_PRELOAD: f64 = 1050.0 / (0.22 * 0.024);

#[test]
fn a_beam_bolt_pretensioned_by_bolt_load_clamps_the_plates_to_mu_times_the_preload() {
    let (mu, p) = (0.3, M24_PRELOAD);
    let deck = beam_bolt_deck(
        "",
        &format!("*Bolt Load, name=B1, elset=BOLT-SECTION, amplitude=PRE\n{p}\n"),
        "*Bolt Load, name=B1, elset=BOLT-SECTION, fix\n",
        mu,
        p,
    );
    let r = run_beam_bolt("beam_bolt_load", &deck, mu, p);
    check_beam_bolt(&r, mu, p);
}

#[test]
fn a_pre_tension_section_loads_a_beam_bolt_as_bolt_load_does() {
    // ABAQUS's way: the pre-tension node 900 (of no element) takes the bolt force as a
    // *Cload on dof 1 and holds the bolt by *Boundary, fixed on dof 1.
    let (mu, p) = (0.3, M24_PRELOAD);
    let deck = beam_bolt_deck(
        "*Node\n900, 0.05, 0.05, 0.01\n*Pre-tension Section, element=500, node=900\n",
        &format!("*Cload, amplitude=PRE\n900, 1, {p}\n"),
        "*Boundary, fixed\n900, 1, 1\n",
        mu,
        p,
    );
    let r = run_beam_bolt("beam_bolt_pre_tension", &deck, mu, p);
    check_beam_bolt(&r, mu, p);
    // The same bolt load as *Bolt Load, elset=BOLT-SECTION: the same run, to round-off.
    let same = beam_bolt_deck(
        "",
        &format!("*Bolt Load, name=B1, elset=BOLT-SECTION, amplitude=PRE\n{p}\n"),
        "*Bolt Load, name=B1, elset=BOLT-SECTION, fix\n",
        mu,
        p,
    );
    let s = run_beam_bolt("beam_bolt_pre_tension_same", &same, mu, p);
    assert!(((r.mean_cfn - s.mean_cfn) / p).abs() < 1e-9);
    assert!(((r.pull_at_slip - s.pull_at_slip) / p).abs() < 1e-9);
}

/// A compressive pretension (`*Bolt Load` with a negative force, SPRINGA sets only): a
/// suspension spring carrying its static load. A 1000 kg mass on a SPRINGA of k = 1e9 N/m
/// above a fixed node, under gravity, the spring pretensioned to -M g in step 1 and fixed
/// (`fix`) in step 2; the same force on a beam bolt is refused with its line.
///
/// A pretension set at a step start acts from the first element pass, after the first
/// accelerations: the mass starts with the half-step velocity -g dt1 / 2 of one free
/// increment (the lag of any force the element pass computes; zero for a ramped bolt),
/// and since a held force has no stiffness it keeps that velocity. So step 1 checks the
/// force balance (S11 = -M g, no acceleration after the first increment) and step 2 the
/// hold (the spring elastic about the length reached: S11 = -M g + k (u - u_fix), the
/// mass sinking shortens it).
#[test]
fn a_compressive_pretension_holds_a_sprung_mass_at_rest() {
    let (m, k, g) = (1000.0, 1e9, 9.81);
    let deck = |load: &str| {
        format!(
            "*Node\n1, 0, 0, 0\n2, 0, 1, 0\n*Element, type=SPRINGA, elset=NEST\n1, 1, 2\n*Spring, elset=NEST\n{k:e}\n*Element, type=MASS, elset=BODY\n2, 2\n*Mass, elset=BODY\n{m:e}\n*Boundary\n1, 1, 3\n2, 1, 1\n2, 3, 3\n*Nset, nset=N2\n2\n*Step, name=preload\n*Dynamic, Explicit\n, 0.05\n{load}*Dload\nBODY, GRAV, {g}, 0, -1, 0\n*Output, history, frequency=1\n*Element Output, elset=NEST\nS11\n*Node Output, nset=N2\nU2, V2\n*End Step\n*Step, name=held\n*Dynamic, Explicit\n, 0.05\n*Bolt Load, name=NEST, elset=NEST, fix\n*End Step\n"
        )
    };
    let d = deck(&format!(
        "*Bolt Load, name=NEST, elset=NEST\n{:e}\n",
        -m * g
    ));
    let dir = out_dir("bolt_compressive_nest");
    let out = run_deck(&d, &dir, "nest", 1);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let (t, s11, u2, v2) = (
        h.time(),
        h.column("S11:E1"),
        h.column("U2:N2"),
        h.column("V2:N2"),
    );
    let fix = t.iter().position(|&x| x >= 0.05 - 1e-12).unwrap();
    let v_lag = -0.5 * g * t[1];
    for i in 1..=fix {
        // The pretension carries the weight exactly (1e-9: the force's round-off) ...
        assert!(
            (s11[i] + m * g).abs() < 1e-9 * m * g,
            "t {}: S11 {}",
            t[i],
            s11[i]
        );
        // ... so the mass keeps the lag's velocity (no acceleration).
        assert!(
            (v2[i] - v_lag).abs() < 1e-9 * v_lag.abs(),
            "t {}: V2 {} vs {v_lag}",
            t[i],
            v2[i]
        );
    }
    // Held: elastic about the length reached (1e-6 M g: k x round-off of u).
    for i in fix + 1..t.len() {
        let elastic = -m * g + k * (u2[i] - u2[fix]);
        assert!(
            (s11[i] - elastic).abs() < 1e-6 * m * g,
            "t {}: S11 {} vs {elastic}",
            t[i],
            s11[i]
        );
    }
    // It does hold: the mass oscillates about the held length by v_lag / omega.
    let amp = v_lag.abs() / (k / m).sqrt();
    let swing = u2[fix..]
        .iter()
        .map(|u| (u - u2[fix]).abs())
        .fold(0.0, f64::max);
    assert!(swing < 2.5 * amp, "swing {swing:e} vs v / omega {amp:e}");
    // A beam bolt in compression: refused at the force's line.
    let beam = "*Node\n1, 0, 0, 0\n2, 0, 1, 0\n*Element, type=B31, elset=BOLT\n1, 1, 2\n*Beam Section, elset=BOLT, material=STEEL, section=CIRC\n0.012\n1., 0., 0.\n*Material, name=STEEL\n*Density\n7850.\n*Elastic\n2.1e11, 0.3\n*Step\n*Dynamic, Explicit\n, 1e-3\n*Bolt Load, name=B, elset=BOLT\n-1e5\n*End Step\n";
    let path = dir.join("beam.inp");
    std::fs::write(&path, beam).unwrap();
    let e = railfe::deck::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("beam.inp:18") && e.contains("for sets of SPRINGA elements only"),
        "{e}"
    );
}
