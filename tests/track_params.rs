//! Jenkins' track parameters derived from a step-load run (`post::track_params`), against
//! the closed form of the track they are derived from: Jenkins' two-mass track itself (002
//! section 3.1), a wheel mass m_u on a linear contact spring K_H over a track mass m_t on a
//! spring k_t and a dashpot c_t, built as a railfe deck (MASS, SPRINGA, DASHPOTA) and run
//! explicitly. The parameters are those FIDELITY_2D section 5 derives for the 2D joint.
//!
//! What the derivation returns, in closed form for this track:
//! - k_t: the static stiffness under the wheel less the contact's, k_t exactly (the step's
//!   force is carried by the track spring alone once the motion has died out).
//! - w_n, zeta of the low mode: the complex eigenvalue lambda = -sigma + i w_d of the damped
//!   two-mass system (its 4 x 4 state matrix): w_n = |lambda|, zeta = sigma / |lambda|.
//!   m_u + m_t is then k_t / |lambda|^2 and c_t = 2 sigma (m_u + m_t): equal to the model's
//!   m_t and c_t up to the contact's compliance (k_t / K_H = 4 %), which the derivation
//!   neglects as Jenkins' low mode does.

mod common;
use common::*;
use railfe::post::track_params::{track_params, StepRun};

#[test]
fn track_parameters_of_the_two_mass_track_from_its_step_response() {
    let (mu, mt, kt, ct, kh) = (500.0_f64, 108.0_f64, 72.4e6_f64, 9.1e3_f64, 1.77e9_f64);
    let (dp, t_step, ramp) = (10e3_f64, 1e-3_f64, 2e-3_f64);
    // Nodes: 1 ground, 2 track mass, 3 wheel; the track spring and dashpot 1-2, the contact
    // spring 2-3; everything moves in y only.
    let deck = format!(
        "*Heading\ntwo-mass track\n*Node\n1, 0, 0, 0\n2, 0, 0.1, 0\n3, 0, 0.2, 0\n\
         *Element, type=SPRINGA, elset=TRACK\n1, 1, 2\n*Spring, elset=TRACK\n{kt:e}\n\
         *Element, type=DASHPOTA, elset=DAMPER\n2, 1, 2\n*Dashpot, elset=DAMPER\n{ct:e}\n\
         *Element, type=SPRINGA, elset=CONTACT\n3, 2, 3\n*Spring, elset=CONTACT\n{kh:e}\n\
         *Element, type=MASS, elset=TRACK-MASS\n4, 2\n*Mass, elset=TRACK-MASS\n{mt:e}\n\
         *Element, type=MASS, elset=WHEEL-MASS\n5, 3\n*Mass, elset=WHEEL-MASS\n{mu:e}\n\
         *Nset, nset=MOVING\n2, 3\n\
         *Amplitude, name=STEP, definition=SMOOTH STEP\n0., 0., {t_step:e}, 0., {:e}, 1.\n\
         *Boundary\n1, 1, 6\nMOVING, 1, 1\nMOVING, 3, 6\n\
         *Step, name=step\n*Dynamic, Explicit\n, 0.2\n\
         *Cload, amplitude=STEP\n3, 2, {:e}\n\
         *Output, history, time interval=1e-5\n*Node Output, nset=MOVING\nU2\n\
         *Element Output, elset=CONTACT\nS11\n*End Step\n",
        t_step + ramp,
        -dp
    );
    let dir = out_dir("track_params_two_mass");
    let out = run_deck(&deck, &dir, "two_mass", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let d: Vec<f64> = h.column("U2:N3").iter().map(|u| -u).collect();
    let f: Vec<f64> = h.column("S11:E3").iter().map(|s| -s).collect();
    let got = track_params(&StepRun {
        t: &t,
        deflection: &d,
        force: &f,
        step_time: t_step,
        ramp,
        before: t_step,
        wheel_mass: mu,
        hertz: kh,
        other_stiffness: 0.0,
        other_damping: 0.0,
    })
    .unwrap();

    // The damped low mode of the state matrix [[0, I], [-M^-1 K, -M^-1 C]].
    let a = nalgebra::Matrix4::new(
        0.0,
        0.0,
        1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        -kh / mu,
        kh / mu,
        0.0,
        0.0,
        kh / mt,
        -(kh + kt) / mt,
        0.0,
        -ct / mt,
    );
    let low = a
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|l| l.im > 0.0)
        .min_by(|x, y| x.norm().total_cmp(&y.norm()))
        .unwrap();
    let (wn, sigma) = (low.norm(), -low.re);
    let total = kt / (wn * wn);
    let ct_closed = 2.0 * sigma * total;
    eprintln!(
        "two-mass track: k_t {:.4e} (model {kt:.4e}), m_t {:.2} kg (closed form {:.2}, model {mt}), \
         c_t {:.4e} (closed form {ct_closed:.4e}, model {ct:.3e}), {:.2} Hz, zeta {:.4}",
        got.kt,
        got.mt,
        total - mu,
        got.ct,
        got.frequency,
        got.zeta
    );
    // k_t: the fitted levels carry the fit's error, ~1e-4 of the step (the crossing
    // interpolation, see post::track_params' unit test) amplified by dd / (dd - dF/K_H) =
    // 1 + k_t/K_H: 1e-3.
    assert!((got.kt - kt).abs() < 1e-3 * kt, "k_t {}", got.kt);
    // w_n from the crossings' mean spacing over 7 periods: the contact mode (4.5 kHz,
    // zeta_h = c_t / (2 m_t w_h) = 0.01, excited by the 2 ms ramp) still rings through the
    // record and shifts each crossing by up to its amplitude over the low mode's slope,
    // a few 1e-3 of w_n; m_u + m_t goes as w_n^-2: 1 %.
    assert!(
        (got.mt + mu - total).abs() < 0.01 * total,
        "m_t {} vs {}",
        got.mt,
        total - mu
    );
    // zeta from the log decrement of 7 periods' extremes; the extremes sit within one
    // history interval of the true ones, whose envelope error is (w h)^2 / 2 ~ 6e-5, but a
    // 2 % fit error of sigma bounds what the unit test shows: 3 %.
    assert!(
        (got.ct - ct_closed).abs() < 0.03 * ct_closed,
        "c_t {} vs {ct_closed}",
        got.ct
    );
    // And the closed forms are the model's parameters up to the contact's compliance,
    // k_t / K_H = 4.1 %: within 2 k_t / K_H of m_t + m_u and of c_t.
    let compliance = kt / kh;
    assert!((total - (mu + mt)).abs() < 2.0 * compliance * (mu + mt));
    assert!((ct_closed - ct).abs() < 2.0 * compliance * ct);
}
