//! Jenkins' track parameters taken from the model itself (issue 17 item 4): k_t, m_t and c_t
//! from a step-load run of the standing wheel, m_e from the frequency of the P1 burst.
//!
//! Jenkins' two-mass model (002 section 3.1; 000 Eq. 1) puts the wheel m_u on the Hertz
//! spring K_H over an effective track mass on the track spring k_t and dashpot c_t. Its
//! low mode is the wheel and the track mass moving together on k_t (the contact is ~25
//! times stiffer), so the response of the standing wheel to a small step of load gives them:
//!
//! - **Step response.** The wheel deflection d(t) (down positive) after the step is fitted
//!   by d = A + e^(-sigma s) (B cos w_d s + C sin w_d s), s = t - t_step: w_d from the mean
//!   spacing of the zero crossings of d - A, sigma from the decay of the successive extremes
//!   (log decrement), A, B, C by linear least squares; twice, the second time about the
//!   fitted A. w_n^2 = w_d^2 + sigma^2, zeta = sigma / w_n.
//! - **k_t** = dF / (dd - dF / K_H): the change of the mean contact force over the change
//!   of the wheel deflection less the Hertz approach (linearised, K_H = dF/d delta at P0).
//!   The mean force before the step is the mean over the `before` window; after it, A's
//!   counterpart: the force's own fit.
//! - **m_u + m_t** = (k_t + k_s) / w_n^2 and **c_t** = 2 zeta w_n (m_u + m_t) - c_s, where
//!   k_s, c_s is whatever else holds the wheel in that mode (the generated model's primary
//!   suspension to the 62 t bogie, which stays put at 54 Hz): Jenkins' k_t, c_t are the
//!   track's alone.
//! - **m_e** from the P1 spike: the wheel and the struck rail mass on the contact spring,
//!   w_1^2 = K_H (1/m_u + 1/m_e), so 1/m_e = w_1^2 / K_H - 1/m_u. The spike's frequency is
//!   read from its rise, a quarter period ([`first_spike`]): the burst of `post::impact` carries
//!   the rail's ~6 kHz ripple, whose crests would set its span.

use super::spectrum::SignalError;

/// Damped oscillation about a level: d = level + e^(-sigma s) (b cos w s + c sin w s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampedFit {
    pub level: f64,
    /// Damped circular frequency w_d, rad/s.
    pub omega_d: f64,
    /// Decay rate sigma, 1/s.
    pub sigma: f64,
    pub b: f64,
    pub c: f64,
}

impl DampedFit {
    /// Undamped circular frequency w_n, rad/s.
    pub fn omega_n(&self) -> f64 {
        self.omega_d.hypot(self.sigma)
    }
    /// Damping ratio sigma / w_n.
    pub fn zeta(&self) -> f64 {
        self.sigma / self.omega_n()
    }
    pub fn at(&self, s: f64) -> f64 {
        let (sn, cs) = (self.omega_d * s).sin_cos();
        self.level + (-self.sigma * s).exp() * (self.b * cs + self.c * sn)
    }
}

/// Fit a damped oscillation to (s, d), s from the step (module comment). Needs at least two
/// full periods.
pub fn fit_damped(s: &[f64], d: &[f64]) -> Result<DampedFit, SignalError> {
    if s.len() != d.len() || s.len() < 16 {
        return Err(SignalError(format!(
            "the step response has {} samples (times) and {} values: at least 16 of each are needed",
            s.len(),
            d.len()
        )));
    }
    let mut level = d.iter().sum::<f64>() / d.len() as f64;
    let mut fit = None;
    for _ in 0..3 {
        let (omega_d, sigma) = frequency_and_decay(s, d, level)?;
        let (a, b, c) = linear_fit(s, d, omega_d, sigma)?;
        level = a;
        fit = Some(DampedFit {
            level: a,
            omega_d,
            sigma,
            b,
            c,
        });
    }
    fit.ok_or_else(|| SignalError("no fit".into()))
}

/// w_d from the zero crossings of d - level, sigma from the log decrement of the extremes.
fn frequency_and_decay(s: &[f64], d: &[f64], level: f64) -> Result<(f64, f64), SignalError> {
    let mut crossings = Vec::new();
    for i in 1..s.len() {
        let (a, b) = (d[i - 1] - level, d[i] - level);
        if a == 0.0 || a * b < 0.0 {
            crossings.push(s[i - 1] + (s[i] - s[i - 1]) * a / (a - b));
        }
    }
    if crossings.len() < 5 {
        return Err(SignalError(format!(
            "the step response crosses its level {} times: at least 5 (two periods) are needed",
            crossings.len()
        )));
    }
    let half = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let omega_d = std::f64::consts::PI / half;
    // The largest |d - level| between successive crossings, and its time.
    let mut extremes = Vec::new();
    for w in crossings.windows(2) {
        let (mut best, mut at) = (0.0_f64, 0.0);
        for i in 0..s.len() {
            if s[i] > w[0] && s[i] < w[1] && (d[i] - level).abs() > best {
                (best, at) = ((d[i] - level).abs(), s[i]);
            }
        }
        if best > 0.0 {
            extremes.push((at, best.ln()));
        }
    }
    // Least-squares slope of ln|extreme| against time: -sigma.
    let n = extremes.len() as f64;
    let (mt, ml) = extremes
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, l)| (a + t / n, b + l / n));
    let (num, den) = extremes.iter().fold((0.0, 0.0), |(a, b), (t, l)| {
        (a + (t - mt) * (l - ml), b + (t - mt) * (t - mt))
    });
    let sigma = if den > 0.0 { -num / den } else { 0.0 };
    Ok((omega_d, sigma.max(0.0)))
}

/// Least squares of d = a + e^(-sigma s) (b cos w s + c sin w s) for (a, b, c).
fn linear_fit(s: &[f64], d: &[f64], w: f64, sigma: f64) -> Result<(f64, f64, f64), SignalError> {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut r = nalgebra::Vector3::<f64>::zeros();
    for (&t, &y) in s.iter().zip(d) {
        let e = (-sigma * t).exp();
        let phi = nalgebra::Vector3::new(1.0, e * (w * t).cos(), e * (w * t).sin());
        m += phi * phi.transpose();
        r += phi * y;
    }
    let x = m
        .lu()
        .solve(&r)
        .ok_or_else(|| SignalError("the step response cannot be fitted (singular)".into()))?;
    Ok((x[0], x[1], x[2]))
}

/// What a step-load run gives: times, the wheel's deflection (down positive) and contact
/// force, when the step starts and how long its ramp lasts.
#[derive(Clone, Debug)]
pub struct StepRun<'a> {
    pub t: &'a [f64],
    pub deflection: &'a [f64],
    pub force: &'a [f64],
    pub step_time: f64,
    pub ramp: f64,
    /// Window before the step over which the settled state is averaged, s.
    pub before: f64,
    /// Wheel mass m_u, kg.
    pub wheel_mass: f64,
    /// Linearised Hertz stiffness dF/d delta at the load, N/m.
    pub hertz: f64,
    /// Other stiffness and damping holding the wheel in the mode (a suspension to a
    /// quasi-fixed body), N/m and N s/m.
    pub other_stiffness: f64,
    pub other_damping: f64,
}

/// Jenkins' track parameters of a step-load run (module comment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackParams {
    pub kt: f64,
    pub mt: f64,
    pub ct: f64,
    /// Frequency of the wheel-on-track mode, Hz, and its damping ratio.
    pub frequency: f64,
    pub zeta: f64,
    /// Changes of the contact force and the wheel deflection.
    pub force_step: f64,
    pub deflection_step: f64,
}

pub fn track_params(run: &StepRun) -> Result<TrackParams, SignalError> {
    let mean = |v: &[f64], a: f64, b: f64| {
        let w: Vec<f64> = run
            .t
            .iter()
            .zip(v)
            .filter(|(t, _)| **t >= a && **t <= b)
            .map(|(_, x)| *x)
            .collect();
        (!w.is_empty()).then(|| w.iter().sum::<f64>() / w.len() as f64)
    };
    let t0 = run.step_time;
    let (d0, f0) = match (
        mean(run.deflection, t0 - run.before, t0),
        mean(run.force, t0 - run.before, t0),
    ) {
        (Some(d), Some(f)) => (d, f),
        _ => {
            return Err(SignalError(format!(
                "no samples in the {} s before the step at {t0} s",
                run.before
            )))
        }
    };
    // Fit from the end of the ramp (the response to a smooth ramp short against the period
    // is the step's, shifted by half the ramp).
    let start = t0 + run.ramp;
    let after: Vec<usize> = (0..run.t.len()).filter(|&i| run.t[i] >= start).collect();
    let s: Vec<f64> = after.iter().map(|&i| run.t[i] - start).collect();
    let d: Vec<f64> = after.iter().map(|&i| run.deflection[i]).collect();
    let f: Vec<f64> = after.iter().map(|&i| run.force[i]).collect();
    let fit = fit_damped(&s, &d)?;
    let force_fit = fit_damped(&s, &f)?;
    let force_step = force_fit.level - f0;
    let deflection_step = fit.level - d0;
    let kt = force_step / (deflection_step - force_step / run.hertz);
    let wn = fit.omega_n();
    let total = (kt + run.other_stiffness) / (wn * wn);
    Ok(TrackParams {
        kt,
        mt: total - run.wheel_mass,
        ct: 2.0 * fit.zeta() * wn * total - run.other_damping,
        frequency: wn / (2.0 * std::f64::consts::PI),
        zeta: fit.zeta(),
        force_step,
        deflection_step,
    })
}

/// m_e of Jenkins' P1 from the P1 burst's frequency f1 (Hz): 1/m_e = w_1^2 / K_H - 1/m_u.
/// An error if the burst is too slow for the wheel on K_H (w_1^2 <= K_H / m_u).
pub fn effective_mass(f1: f64, hertz: f64, wheel_mass: f64) -> Result<f64, SignalError> {
    let w1 = 2.0 * std::f64::consts::PI * f1;
    let inv = w1 * w1 / hertz - 1.0 / wheel_mass;
    if !(inv > 0.0 && inv.is_finite()) {
        return Err(SignalError(format!(
            "a burst at {f1} Hz is below the wheel's own frequency on the contact spring \
             ({:.1} Hz): no effective rail mass gives it",
            (hertz / wheel_mass).sqrt() / (2.0 * std::f64::consts::PI)
        )));
    }
    Ok(1.0 / inv)
}

/// Cut-off below which the P1 spike is read, Hz: between the spike of a wheel striking a
/// rail end or a dip (1-2 kHz, FIDELITY_2D section 5) and the rail's local ripple on it
/// (about 6 kHz in the 2D model). The forward-backward 4th-order Butterworth passes 1.8 kHz
/// with gain 0.98 and 6 kHz with 0.004.
pub const SPIKE_CUTOFF: f64 = 3000.0;

/// The frequency of the first P1 spike of the force `f` (Hz) and its rise (start, peak),
/// s. The spike is the first excursion, after `window.0`, of F_s - L above zero that reaches
/// half the largest one in `window`, where F_s is F low-passed at [`SPIKE_CUTOFF`] over the
/// window (which must be sampled finely, a 10 us history) and L the P2-band low-pass of the
/// whole record at `cutoff` (post::impact). Its peak is F_s's largest value in the excursion
/// (the zero-phase filter keeps a symmetric pulse's peak where it is; it widens the pulse,
/// so the excursion's own length would read the spike slow); its start is where the raw
/// F - L last crosses zero before the peak. Start to peak is a quarter period.
pub fn first_spike(
    t: &[f64],
    f: &[f64],
    window: (f64, f64),
    cutoff: f64,
) -> Result<(f64, (f64, f64)), SignalError> {
    let low = super::impact::low_pass(t, f, cutoff)?;
    let inside: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= window.0 && t[i] <= window.1)
        .collect();
    let tw: Vec<f64> = inside.iter().map(|&i| t[i]).collect();
    let fw: Vec<f64> = inside.iter().map(|&i| f[i]).collect();
    let smooth = super::impact::low_pass(&tw, &fw, SPIKE_CUTOFF)?;
    let h: Vec<f64> = inside
        .iter()
        .zip(&smooth)
        .map(|(&i, s)| s - low[i])
        .collect();
    let raw: Vec<f64> = inside.iter().map(|&i| f[i] - low[i]).collect();
    let largest = h.iter().fold(0.0_f64, |m, &x| m.max(x));
    if largest <= 0.0 {
        return Err(SignalError("no spike above the low-passed force".into()));
    }
    let k = h
        .iter()
        .position(|&x| x >= 0.5 * largest)
        .unwrap_or_default();
    let mut end = k;
    while end + 1 < h.len() && h[end + 1] > 0.0 {
        end += 1;
    }
    let peak = (k..=end)
        .max_by(|&a, &b| h[a].total_cmp(&h[b]))
        .unwrap_or(k);
    let mut a = peak;
    while a > 0 && raw[a - 1] > 0.0 {
        a -= 1;
    }
    if a == 0 || end + 1 == h.len() {
        return Err(SignalError(
            "the first spike is not inside the window".to_string(),
        ));
    }
    // The zero crossing of the raw F - L, interpolated.
    let start = tw[a - 1] + (tw[a] - tw[a - 1]) * raw[a - 1] / (raw[a - 1] - raw[a]);
    Ok((0.25 / (tw[peak] - start), (start, tw[peak])))
}

/// The frequency of a burst of `crests` strong crests over `span` seconds (module comment).
pub fn burst_frequency(span: f64, crests: usize) -> f64 {
    (crests as f64 - 0.5) / span
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damped_step_response_is_fitted_exactly() {
        // d = A + e^(-sigma s)(B cos + C sin), 54 Hz, zeta 0.02, 0.1 s at 10 us: the fit
        // recovers the parameters to the sampling's and the crossing interpolation's error
        // (1e-4 of the frequency: linear interpolation of a zero over 10 us of a 18.5 ms
        // period errs by ~(w h)^2 / 8).
        let (a, wd, sigma, b, c): (f64, f64, f64, f64, f64) =
            (1.2e-3, 2.0 * std::f64::consts::PI * 54.0, 6.8, -1e-4, 3e-5);
        let s: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-5).collect();
        let d: Vec<f64> = s
            .iter()
            .map(|&t| a + (-sigma * t).exp() * (b * (wd * t).cos() + c * (wd * t).sin()))
            .collect();
        let f = fit_damped(&s, &d).unwrap();
        assert!((f.omega_d - wd).abs() < 1e-4 * wd, "{f:?}");
        assert!((f.sigma - sigma).abs() < 2e-2 * sigma, "{f:?}");
        assert!((f.level - a).abs() < 1e-4 * b.abs(), "{f:?}");
    }

    #[test]
    fn the_first_spike_is_read_through_the_ripple() {
        // P0 = 100 kN, a 1.8 kHz half-sine spike of 50 kN at t = 0.1 s, a 6 kHz ripple of
        // 8 kN on it and after it, a 50 Hz hump of 20 kN starting with it; 10 us samples.
        // The spike's quarter period is 0.139 ms: its peak on the 10 us grid (+-5 us, 4 %
        // of the quarter) and the start where F - L crosses zero, late by L's share of
        // the spike (~2 kN over a rise of 565 kN/ms: 2 %): 5 %.
        let f1 = 1800.0;
        let t: Vec<f64> = (0..20_000).map(|k| k as f64 * 1e-5).collect();
        let f: Vec<f64> = t
            .iter()
            .map(|&t| {
                let s = t - 0.1;
                let spike = if (0.0..0.5 / f1).contains(&s) {
                    50e3 * (2.0 * std::f64::consts::PI * f1 * s).sin()
                } else {
                    0.0
                };
                let ripple = if s > 0.0 && s < 0.003 {
                    8e3 * (2.0 * std::f64::consts::PI * 6000.0 * s).sin()
                } else {
                    0.0
                };
                let hump = if (0.0..0.02).contains(&s) {
                    10e3 * (1.0 - (2.0 * std::f64::consts::PI * 50.0 * s).cos())
                } else {
                    0.0
                };
                100e3 + spike + ripple + hump
            })
            .collect();
        let (f, (a, b)) = first_spike(&t, &f, (0.095, 0.11), 200.0).unwrap();
        assert!((f - f1).abs() < 0.05 * f1, "{f} Hz over {a}..{b}");
        assert!((a - 0.1).abs() < 0.05 / f1, "{a}");
        assert!((b - 0.1 - 0.25 / f1).abs() < 0.05 / f1, "{b}");
    }

    #[test]
    fn the_effective_mass_inverts_the_contact_frequency() {
        // m_u = 500 kg, m_e = 17 kg on K_H = 1.77e9 N/m: w1^2 = K_H (1/500 + 1/17).
        let (kh, mu, me): (f64, f64, f64) = (1.77e9, 500.0, 17.0);
        let f1 = (kh * (1.0 / mu + 1.0 / me)).sqrt() / (2.0 * std::f64::consts::PI);
        assert!((effective_mass(f1, kh, mu).unwrap() - me).abs() < 1e-9 * me);
        assert!(effective_mass(10.0, kh, mu).is_err());
        // A single-crest burst spans half a period.
        assert!((burst_frequency(0.3e-3, 1) - 1.0 / 0.6e-3).abs() < 1e-9);
    }
}
