//! P1 and P2 impact peaks of a wheel-rail force history and their dynamic impact factors.
//!
//! Definitions (000_1317db0923a0a71d section 1.2, 002 section 3.1): P1 is the short,
//! high-frequency (200-1000 Hz) force peak within about half a millisecond of the wheel
//! reaching the joint; P2 is the delayed, low-frequency (50-200 Hz) peak, "the highest peak
//! just after the high frequency shocks are damped out" (000 Fig. 3(b)).
//!
//! Algorithm, chosen so that P2 is found even when the shocks have not quite died out when the
//! low-frequency hump peaks (a lightly damped track rings for milliseconds):
//! 1. The force is split into a low-frequency part L and the high-frequency remainder
//!    H = F - L. L is a zero-phase (forward-backward) 4th-order Butterworth low-pass at the
//!    cut-off f_c (default 200 Hz, between the P2 band and the P1 band), run on the uniform
//!    resampling of the history (see `spectrum`) and interpolated back to the output times.
//!    Forward-backward squares the gain: 1 - 1e-4 at f_c/3, 4e-6 at 5 f_c.
//! 2. The first shock is the first crest of H after the start time (the wheel at the joint)
//!    that reaches half the largest H; P1 is the crest of the raw force at that shock (from
//!    the shock sample, uphill to the local maximum of F). A fixed time window would not do:
//!    the low-frequency hump can rise above the first crest within a millisecond.
//! 3. P2 is the highest local maximum of L later than 1/(2 f_c) after P1 (the low-pass
//!    response to the P1 spike itself has faded by then). Where the shocks have died out this
//!    is the raw peak of Fig. 3(b); where they still ring, it is the hump without the ripple.
//! 4. The shocks are reported as died out at the last time |H| exceeds `decay` (10 %) of its
//!    largest value.
//!
//! The static load P0 is given, or the mean force up to the start time.

use super::spectrum::{check_series, interpolate, resample_uniform, SignalError};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactOptions {
    /// When the wheel reaches the joint, s (`None`: the first sample).
    pub start: Option<f64>,
    /// Static wheel load P0, N (`None`: the mean force up to `start`).
    pub static_load: Option<f64>,
    /// Cut-off between the P2 and P1 frequency bands, Hz.
    pub cutoff: f64,
    /// Fraction of the largest |H| below which the shocks count as died out.
    pub decay: f64,
}

impl Default for ImpactOptions {
    fn default() -> Self {
        ImpactOptions {
            start: None,
            static_load: None,
            cutoff: 200.0,
            decay: 0.1,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// s.
    pub time: f64,
    /// N (the unit of the column).
    pub value: f64,
    /// Dynamic impact factor value / P0.
    pub factor: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactPeaks {
    pub p0: f64,
    pub p1: Peak,
    pub p2: Peak,
    /// Last time the high-frequency part exceeds `decay` of its peak, s.
    pub shocks_end: f64,
    /// The cut-off used, Hz.
    pub cutoff: f64,
}

/// P1 and P2 of the force `f` at times `t` (algorithm in the module comment).
pub fn impact_peaks(
    t: &[f64],
    f: &[f64],
    opts: &ImpactOptions,
) -> Result<ImpactPeaks, SignalError> {
    check_series(t, f, 8)?;
    let uniform = resample_uniform(t, f);
    let fs = 1.0 / uniform.dt;
    if !(opts.cutoff > 0.0 && opts.cutoff < 0.25 * fs) {
        return Err(SignalError(format!(
            "cut-off {} Hz must be positive and below a quarter of the sampling rate ({:.6e} Hz)",
            opts.cutoff, fs
        )));
    }
    let start = opts.start.unwrap_or(t[0]);
    let first = t.partition_point(|&s| s < start);
    if first >= t.len() {
        return Err(SignalError(format!(
            "start time {start:e} s is after the record"
        )));
    }
    let p0 = match opts.static_load {
        Some(p0) => p0,
        None => {
            let before = &f[..t.partition_point(|&s| s <= start).max(1)];
            before.iter().sum::<f64>() / before.len() as f64
        }
    };
    if p0 == 0.0 || !p0.is_finite() {
        return Err(SignalError(format!(
            "static load P0 = {p0:e}: give a nonzero one"
        )));
    }

    let smooth = zero_phase_lowpass(&uniform.values, opts.cutoff / fs);
    let uniform_times: Vec<f64> = (0..smooth.len())
        .map(|k| uniform.t0 + k as f64 * uniform.dt)
        .collect();
    let low = interpolate(&uniform_times, &smooth, t.iter().copied());
    let high: Vec<f64> = f.iter().zip(&low).map(|(f, l)| f - l).collect();

    let after = first..t.len();
    let tallest = after.clone().map(|i| high[i]).fold(f64::MIN, f64::max);
    let shock = after
        .clone()
        .find(|&i| high[i] >= 0.5 * tallest && high.get(i + 1).is_none_or(|&next| next <= high[i]))
        .expect("the tallest crest qualifies");
    let p1 = uphill(f, shock);
    let half = 0.5 / opts.cutoff;

    let largest = after.clone().map(|i| high[i].abs()).fold(0.0, f64::max);
    let shocks_end = after
        .clone()
        .rev()
        .find(|&i| high[i].abs() >= opts.decay * largest)
        .map_or(start, |i| t[i]);

    let later = t.partition_point(|&s| s <= t[p1] + half);
    let p2 = (later.max(1)..t.len().saturating_sub(1))
        .filter(|&i| low[i] >= low[i - 1] && low[i] >= low[i + 1])
        .max_by(|&a, &b| low[a].total_cmp(&low[b]))
        .ok_or_else(|| {
            SignalError(format!(
                "no low-frequency peak after P1 (t = {:e} s): the record ends too soon",
                t[p1]
            ))
        })?;

    let peak = |time: f64, value: f64| Peak {
        time,
        value,
        factor: value / p0,
    };
    Ok(ImpactPeaks {
        p0,
        p1: peak(t[p1], f[p1]),
        p2: peak(t[p2], low[p2]),
        shocks_end,
        cutoff: opts.cutoff,
    })
}

/// The local maximum of `v` reached from sample `i` by stepping to the larger neighbour.
fn uphill(v: &[f64], mut i: usize) -> usize {
    loop {
        let left = if i > 0 { v[i - 1] } else { f64::MIN };
        let right = v.get(i + 1).copied().unwrap_or(f64::MIN);
        if right > v[i] && right >= left {
            i += 1;
        } else if left > v[i] {
            i -= 1;
        } else {
            return i;
        }
    }
}

/// Zero-phase 4th-order Butterworth low-pass of uniform samples `x`; `fc_over_fs` is the
/// cut-off over the sampling rate (< 1/2). Two biquads (bilinear transform, Q = 0.5412 and
/// 1.3066), run forward then backward. The ends are padded with their edge values for four
/// cut-off periods and the sections start in their steady state, so a constant record comes
/// out unchanged and a record starting at rest shows no start-up transient.
pub fn zero_phase_lowpass(x: &[f64], fc_over_fs: f64) -> Vec<f64> {
    let sections = butterworth4(fc_over_fs);
    let pad = (4.0 / fc_over_fs).ceil() as usize;
    let (first, last) = (x[0], x[x.len() - 1]);
    let mut y: Vec<f64> = std::iter::repeat_n(first, pad)
        .chain(x.iter().copied())
        .chain(std::iter::repeat_n(last, pad))
        .collect();
    for _pass in 0..2 {
        for s in &sections {
            s.filter_in_place(&mut y);
        }
        y.reverse();
    }
    y[pad..pad + x.len()].to_vec()
}

/// A biquad in transposed direct form II, normalised so that a0 = 1.
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn lowpass(k: f64, q: f64) -> Self {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        }
    }

    fn filter_in_place(&self, y: &mut [f64]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        // Steady state for a constant input y[0] (unit DC gain): output equals input.
        let x0 = y[0];
        let mut z1 = (1.0 - b0) * x0;
        let mut z2 = (b2 - a2) * x0;
        for v in y.iter_mut() {
            let x = *v;
            let out = b0 * x + z1;
            z1 = b1 * x - a1 * out + z2;
            z2 = b2 * x - a2 * out;
            *v = out;
        }
    }
}

fn butterworth4(fc_over_fs: f64) -> [Biquad; 2] {
    let k = (std::f64::consts::PI * fc_over_fs).tan();
    // Q of the pole pairs of a 4th-order Butterworth: 1 / (2 cos(pi/8)), 1 / (2 cos(3 pi/8)).
    let q = |m: f64| 1.0 / (2.0 * (m * std::f64::consts::PI / 8.0).cos());
    [Biquad::lowpass(k, q(1.0)), Biquad::lowpass(k, q(3.0))]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn lowpass_gain_matches_butterworth() {
        // Forward-backward 4th order: |H|^2 = 1/(1 + (f/fc)^8) with the bilinear warp; at
        // f = fc exactly 1/2, at fc/4 1 - 1.5e-5, at 5 fc below 3e-6 (plus warp). A sine
        // through the filter, read in the middle of the record, shows these gains to 1e-3.
        let fs = 20_000.0;
        let fc = 200.0;
        let n = 20_000;
        for (f, gain) in [(50.0, 1.0), (200.0, 0.5), (1000.0, 0.0)] {
            let x: Vec<f64> = (0..n)
                .map(|k| (2.0 * PI * f * k as f64 / fs).sin())
                .collect();
            let y = zero_phase_lowpass(&x, fc / fs);
            let amp = y[n / 4..3 * n / 4]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((amp - gain).abs() < 2e-3, "{f} Hz: {amp}");
        }
        // Zero phase: the filtered 50 Hz sine is in phase with the input.
        let x: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * 50.0 * k as f64 / fs).sin())
            .collect();
        let y = zero_phase_lowpass(&x, fc / fs);
        let mid = n / 2 + 100; // a crest: 50 Hz at 20 kHz has its crests every 400 samples
        assert!((y[mid] - x[mid]).abs() < 1e-3);
    }

    /// P0 + a 1 kHz burst decaying in tau, starting at t0, + a raised-cosine hump of
    /// duration 20 ms (a 50 Hz bump) starting at t0.
    fn burst_and_hump(t: f64, t0: f64, p0: f64, a1: f64, tau: f64, a2: f64) -> f64 {
        let s = t - t0;
        if s < 0.0 {
            return p0;
        }
        let burst = a1 * (-s / tau).exp() * (2.0 * PI * 1000.0 * s).sin();
        let hump = if s < 0.02 {
            a2 * (PI * s / 0.02).sin().powi(2)
        } else {
            0.0
        };
        p0 + burst + hump
    }

    #[test]
    fn synthetic_burst_and_hump() {
        let (t0, p0, a1, tau, a2) = (0.005, 100e3, 80e3, 0.5e-3, 30e3);
        // Non-uniform output times: alternately 10 and 15 us apart, 50 ms of record.
        let mut t = vec![0.0];
        while *t.last().unwrap() < 0.05 {
            let step = if t.len() % 2 == 0 { 10e-6 } else { 15e-6 };
            t.push(t.last().unwrap() + step);
        }
        let f: Vec<f64> = t
            .iter()
            .map(|&s| burst_and_hump(s, t0, p0, a1, tau, a2))
            .collect();
        let opts = ImpactOptions {
            start: Some(t0),
            ..Default::default()
        };
        let peaks = impact_peaks(&t, &f, &opts).unwrap();
        // The known peaks, from the formula on a 10 ns grid: P1 is the first burst crest
        // (near t0 + 0.2 ms), P2 the hump top P0 + a2 at t0 + 10 ms (the burst is e^-20 there).
        let fine =
            |a: f64, b: f64| (0..=((b - a) / 1e-8) as usize).map(move |k| a + k as f64 * 1e-8);
        let p1_true = fine(t0, t0 + 1e-3)
            .map(|s| burst_and_hump(s, t0, p0, a1, tau, a2))
            .fold(f64::MIN, f64::max);
        assert!((peaks.p0 - p0).abs() < 1e-9 * p0);
        // The output sampling (<= 15 us at 1 kHz) misses a crest by at most
        // a1 (2 pi 1000 * 7.5e-6)^2 / 2 = 0.9 % of a1, 0.45 % of P1: 0.5 %.
        assert!(
            (peaks.p1.value - p1_true).abs() < 0.005 * p1_true,
            "P1 {:?} vs {p1_true}",
            peaks.p1
        );
        // The crest of e^(-s/tau) sin(w s) is at atan(w tau)/w = 0.2009 ms; within a sample.
        let crest = (2.0 * PI * 1000.0 * tau).atan() / (2.0 * PI * 1000.0);
        assert!(
            (peaks.p1.time - (t0 + crest)).abs() < 15e-6,
            "{:?}",
            peaks.p1
        );
        // P2: the hump's spectrum is below f_c/4 except for a tail under 1e-3 of a2, so the
        // low-pass reads its top within 0.2 % of a2 (60 N of 130 kN: 0.1 %).
        let p2_true = p0 + a2;
        assert!(
            (peaks.p2.value - p2_true).abs() < 0.001 * p2_true,
            "P2 {:?}",
            peaks.p2
        );
        assert!(
            (peaks.p2.time - (t0 + 0.01)).abs() < 0.2e-3,
            "{:?}",
            peaks.p2
        );
        assert!((peaks.p1.factor - peaks.p1.value / p0).abs() < 1e-12);
        // The burst falls to 10 % of its first crest after tau ln(10 e^-0.5) = 0.9 ms.
        assert!(
            peaks.shocks_end > t0 + 0.5e-3 && peaks.shocks_end < t0 + 1.5e-3,
            "{}",
            peaks.shocks_end
        );
    }

    #[test]
    fn p2_larger_than_p1_is_still_found() {
        // A hump larger than the burst (000 notes P2 can exceed P1 for heavy unsprung mass):
        // P1 stays the burst crest, P2 the hump.
        let (t0, p0, a1, tau, a2) = (0.0, 50e3, 10e3, 0.3e-3, 40e3);
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 10e-6).collect();
        let f: Vec<f64> = t
            .iter()
            .map(|&s| burst_and_hump(s, t0, p0, a1, tau, a2))
            .collect();
        let peaks = impact_peaks(
            &t,
            &f,
            &ImpactOptions {
                static_load: Some(p0),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(peaks.p1.time < 1e-3, "{:?}", peaks.p1);
        assert!(
            (peaks.p2.value - (p0 + a2)).abs() < 0.001 * (p0 + a2),
            "{:?}",
            peaks.p2
        );
        assert!(peaks.p2.factor > peaks.p1.factor);
    }

    /// The state of the 2-DOF Jenkins-like model: wheel (mass mu, static load p0) on a linear
    /// contact spring kh (which cannot pull) over a track mass mt on kt and ct.
    struct TwoDof {
        mu: f64,
        mt: f64,
        kh: f64,
        kt: f64,
        ct: f64,
        p0: f64,
    }

    impl TwoDof {
        /// Contact force for wheel and track displacements (down positive, from unloaded).
        fn contact(&self, zw: f64, zt: f64) -> f64 {
            (self.kh * (zw - zt)).max(0.0)
        }

        fn acceleration(&self, s: [f64; 4]) -> [f64; 4] {
            let [zw, zt, vw, vt] = s;
            let fc = self.contact(zw, zt);
            [
                vw,
                vt,
                (self.p0 - fc) / self.mu,
                (fc - self.kt * zt - self.ct * vt) / self.mt,
            ]
        }

        /// From static equilibrium, the wheel meets the joint at t0 with a downward velocity
        /// jump v0 = 2 alpha V relative to the rail (000 Eq. 9); RK4 with step h, output every
        /// `every` steps. Returns (t, contact force).
        fn simulate(
            &self,
            v0: f64,
            t0: f64,
            t_end: f64,
            h: f64,
            every: usize,
        ) -> (Vec<f64>, Vec<f64>) {
            let zt = self.p0 / self.kt;
            let mut s = [zt + self.p0 / self.kh, zt, 0.0, 0.0];
            let (mut t, mut out_t, mut out_f) = (0.0, vec![], vec![]);
            let mut step = 0usize;
            let mut jumped = false;
            while t <= t_end {
                if !jumped && t >= t0 {
                    s[2] += v0;
                    jumped = true;
                }
                if step.is_multiple_of(every) {
                    out_t.push(t);
                    out_f.push(self.contact(s[0], s[1]));
                }
                let add =
                    |a: [f64; 4], b: [f64; 4], c: f64| std::array::from_fn(|i| a[i] + c * b[i]);
                let k1 = self.acceleration(s);
                let k2 = self.acceleration(add(s, k1, h / 2.0));
                let k3 = self.acceleration(add(s, k2, h / 2.0));
                let k4 = self.acceleration(add(s, k3, h));
                s = std::array::from_fn(|i| {
                    s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                });
                t += h;
                step += 1;
            }
            (out_t, out_f)
        }

        /// Undamped modes: omega^2 and the contact-force amplitude mu^2 v0 omega / m_i of each
        /// mode for a wheel velocity jump v0 (mode shape (1, r), r = 1 - omega^2 mu / kh,
        /// modal mass m_i = mu + mt r^2, participation mu v0). Low mode first.
        fn modes(&self, v0: f64) -> [(f64, f64); 2] {
            let (a, b, c) = (
                self.mu * self.mt,
                -(self.kh * self.mt + (self.kh + self.kt) * self.mu),
                self.kh * self.kt,
            );
            let disc = (b * b - 4.0 * a * c).sqrt();
            [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)].map(|w2| {
                let r = 1.0 - w2 * self.mu / self.kh;
                let modal_mass = self.mu + self.mt * r * r;
                (w2.sqrt(), self.mu * self.mu * v0 * w2.sqrt() / modal_mass)
            })
        }
    }

    #[test]
    fn jenkins_like_two_dof_undamped() {
        // Wheel 1000 kg at 100 kN, Hertz 1.4 GN/m, rail mass 60 kg on 150 MN/m (the
        // Jenkins/REFERENCE constants), 2 alpha V = 0.005 * 27.78 m/s. Without damping the
        // contact force is exactly P0 + A_l sin(w_l s) + A_h sin(w_h s) (s = t - t0): the known
        // P1 is its largest value in the first high-mode period, the known P2 is P0 + A_l.
        let m = TwoDof {
            mu: 1000.0,
            mt: 60.0,
            kh: 1.4e9,
            kt: 150e6,
            ct: 0.0,
            p0: 100e3,
        };
        let v0 = 0.005 * 27.78;
        let [(wl, al), (wh, ah)] = m.modes(v0);
        assert!(m.p0 - al - ah > 0.0); // the contact stays closed: the force stays linear
        let t0 = 2e-3;
        let (t, f) = m.simulate(v0, t0, 0.05, 1e-6, 10);
        let exact = |s: f64| m.p0 + al * (wl * s).sin() + ah * (wh * s).sin();
        let period = 2.0 * PI / wh;
        let p1_true = (0..=100_000)
            .map(|k| exact(k as f64 * period / 1e5))
            .fold(f64::MIN, f64::max);
        let peaks = impact_peaks(
            &t,
            &f,
            &ImpactOptions {
                start: Some(t0),
                ..Default::default()
            },
        )
        .unwrap();
        // Sampling at 10 us misses the 860 Hz crest by at most ah (w_h 5 us)^2 / 2 = 0.04 % of
        // P1; RK4 at 1 us is exact to 1e-8: 0.1 %.
        assert!(
            (peaks.p1.value - p1_true).abs() < 1e-3 * p1_true,
            "P1 {:?} vs {p1_true}",
            peaks.p1
        );
        // Jenkins' P1 (000 Eq. 1, m_e = m_t) neglects k_t and the low mode: within 5 %.
        let jenkins = m.p0 + v0 * (m.kh * m.mt / (1.0 + m.mt / m.mu)).sqrt();
        assert!(
            (peaks.p1.value - jenkins).abs() < 0.05 * jenkins,
            "{} vs Jenkins {jenkins}",
            peaks.p1.value
        );
        // The low-pass passes the 60 Hz mode with gain 1 - 7e-5 and leaves 1.5e-5 of the
        // 860 Hz ringing (which never dies without damping). But the low mode starts at t0
        // with a slope jump A_l w_l (the wheel's velocity jump), and the zero-phase low-pass
        // smears that kink over about 1/f_c = 5 ms, which reaches the P2 time (4.2 ms): a ramp
        // into the filter errs by about A_l w_l/(2 pi f_c) = 15 kN times its few-percent
        // overshoot, some 300 N = 0.2 % of P2. 0.5 % bounds it.
        let p2_true = m.p0 + al;
        assert!(
            (peaks.p2.value - p2_true).abs() < 5e-3 * p2_true,
            "P2 {:?} vs {p2_true}",
            peaks.p2
        );
        assert!(
            (peaks.p2.time - (t0 + PI / (2.0 * wl))).abs() < 0.1e-3,
            "{:?}",
            peaks.p2
        );
    }

    #[test]
    fn jenkins_like_two_dof_damped() {
        // The same with the track dashpot 55.5 kNs/m: the ringing dies within a few ms. The
        // known P2 is that of the rigid-contact model (Jenkins' P2 model): mu + mt on kt, ct
        // with the shared velocity mu v0/(mu + mt); contact force increment
        // mu/(mu + mt) (kt x + ct x'), x = (v/wd) e^(-zeta w s) sin(wd s). That is Jenkins'
        // approximation: it ignores the ~0.3 ms the wheel and track take to reach the shared
        // velocity through the contact spring (the P1 shock), 1/15 of the 4.3 ms rise of P2,
        // and its damping force jumps at t0 where the real one does not; with the smear of the
        // start kink by the low-pass (see the undamped test): 3 % of the increment.
        let m = TwoDof {
            mu: 1000.0,
            mt: 60.0,
            kh: 1.4e9,
            kt: 150e6,
            ct: 55.5e3,
            p0: 100e3,
        };
        let v0 = 0.005 * 27.78;
        let t0 = 2e-3;
        let (t, f) = m.simulate(v0, t0, 0.05, 1e-6, 10);
        let peaks = impact_peaks(
            &t,
            &f,
            &ImpactOptions {
                start: Some(t0),
                ..Default::default()
            },
        )
        .unwrap();
        let total = m.mu + m.mt;
        let w = (m.kt / total).sqrt();
        let zeta = m.ct / (2.0 * (m.kt * total).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let v = m.mu * v0 / total;
        let force = |s: f64| {
            let e = (-zeta * w * s).exp();
            let x = v / wd * e * (wd * s).sin();
            let xd = v / wd * e * (wd * (wd * s).cos() - zeta * w * (wd * s).sin());
            m.p0 + m.mu / total * (m.kt * x + m.ct * xd)
        };
        let p2_true = (0..=100_000)
            .map(|k| force(k as f64 * 1e-7))
            .fold(f64::MIN, f64::max);
        assert!(
            (peaks.p2.value - p2_true).abs() < 0.03 * (p2_true - m.p0),
            "P2 {:?} vs {p2_true}",
            peaks.p2
        );
        // P1 is the first crest, within the first high-mode half period (0.6 ms); here it is
        // below P2 (141 vs 144 kN), the case 000 notes for a heavy unsprung mass.
        assert!(
            peaks.p1.time > t0 && peaks.p1.time - t0 < 0.6e-3,
            "{:?}",
            peaks
        );
        assert!(peaks.shocks_end < t0 + 10e-3, "{}", peaks.shocks_end);
    }

    #[test]
    fn bad_input_is_an_error() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-4).collect();
        let f = vec![1.0; 100];
        let too_high = ImpactOptions {
            cutoff: 5000.0,
            ..Default::default()
        };
        assert!(impact_peaks(&t, &f, &too_high).is_err());
        let late = ImpactOptions {
            start: Some(1.0),
            ..Default::default()
        };
        assert!(impact_peaks(&t, &f, &late).is_err());
        assert!(impact_peaks(&t[..4], &f[..4], &ImpactOptions::default()).is_err());
    }
}
