//! Amplitude spectra and transfer functions of history columns, and the small pieces of
//! signal handling the other post-processors share: reading `history.csv` back and resampling
//! a history onto a uniform time grid.
//!
//! Resampling: the explicit solver writes history rows at output times that need not be
//! equally spaced (an interval rounded to whole increments, a shrinking stable increment). An
//! FFT needs uniform samples, so a column is linearly interpolated onto `n` equally spaced
//! times from the first to the last sample, `n` the number of rows (the mean interval). Linear
//! interpolation attenuates a component of frequency f by about sinc^2(f dt), below 1 % for
//! f < 0.08/dt, i.e. well inside the Nyquist band for any frequency the history resolves.
//!
//! Spectrum scaling: the mean is removed, the window applied, and the one-sided amplitude is
//! 2 |X_k| / sum(w) (coherent-gain corrected), so a sine of amplitude A on a bin reads A. Bin 0
//! holds |mean|.

use crate::error::Error;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use std::path::Path;

/// Bad input to a post-processor (too few samples, unknown column, ...).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SignalError(pub String);

impl From<SignalError> for Error {
    fn from(e: SignalError) -> Self {
        Error::io("post-processing", std::io::Error::other(e))
    }
}

/// Check that `t` and `y` describe a usable time series: same length, at least `min` samples,
/// finite values, strictly increasing time.
pub fn check_series(t: &[f64], y: &[f64], min: usize) -> Result<(), SignalError> {
    if t.len() != y.len() {
        return Err(SignalError(format!(
            "{} times for {} values",
            t.len(),
            y.len()
        )));
    }
    if t.len() < min {
        return Err(SignalError(format!(
            "{} samples; at least {min} are needed",
            t.len()
        )));
    }
    if let Some(i) = (0..t.len()).find(|&i| !t[i].is_finite() || !y[i].is_finite()) {
        return Err(SignalError(format!(
            "sample {i} (t = {:e}) is not finite",
            t[i]
        )));
    }
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return Err(SignalError(format!(
            "time does not increase at sample {i} (t = {:e})",
            t[i]
        )));
    }
    Ok(())
}

/// A series on uniform times `t0 + k dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct Uniform {
    pub t0: f64,
    pub dt: f64,
    pub values: Vec<f64>,
}

/// Linear interpolation of (t, y) onto as many equally spaced times from `t[0]` to the last
/// time (see the module comment). `t` strictly increasing (use [`check_series`]).
pub fn resample_uniform(t: &[f64], y: &[f64]) -> Uniform {
    let n = t.len();
    let t0 = t[0];
    let dt = (t[n - 1] - t0) / (n - 1) as f64;
    let times = (0..n).map(|k| t0 + k as f64 * dt);
    Uniform {
        t0,
        dt,
        values: interpolate(t, y, times),
    }
}

/// Values of the piecewise-linear (t, y) at increasing `times` (clamped at the ends).
pub fn interpolate(t: &[f64], y: &[f64], times: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut j = 0;
    times
        .map(|s| {
            while j + 2 < t.len() && t[j + 1] < s {
                j += 1;
            }
            let (ta, tb) = (t[j], t[j + 1]);
            let w = ((s - ta) / (tb - ta)).clamp(0.0, 1.0);
            y[j] + w * (y[j + 1] - y[j])
        })
        .collect()
}

/// Window applied before the FFT.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Window {
    /// Hann (raised cosine): low leakage, amplitude exact on a bin.
    #[default]
    Hann,
    /// No window (rectangular).
    Rectangular,
}

impl Window {
    fn weights(self, n: usize) -> Vec<f64> {
        match self {
            Window::Rectangular => vec![1.0; n],
            // The periodic Hann window: its coherent gain is exactly 1/2 for any n.
            Window::Hann => (0..n)
                .map(|k| {
                    let phase = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    0.5 * (1.0 - phase.cos())
                })
                .collect(),
        }
    }
}

/// A one-sided spectrum: `frequency[k] = k df`, Hz.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub df: f64,
    pub frequency: Vec<f64>,
    /// Amplitude (same unit as the column), or |H| for a transfer function.
    pub value: Vec<f64>,
}

/// The windowed FFT of a resampled, mean-free series: bins 0..=n/2.
struct Bins {
    df: f64,
    bins: Vec<Complex<f64>>,
    /// Sum of the window weights.
    gain: f64,
    mean: f64,
}

/// Windowed FFT of the uniform resampling of (t, y) with the mean removed.
fn one_sided_fft(t: &[f64], y: &[f64], window: Window) -> Result<Bins, SignalError> {
    check_series(t, y, 4)?;
    let uniform = resample_uniform(t, y);
    let n = uniform.values.len();
    let mean = uniform.values.iter().sum::<f64>() / n as f64;
    let w = window.weights(n);
    let gain: f64 = w.iter().sum();
    let mut buffer: Vec<Complex<f64>> = uniform
        .values
        .iter()
        .zip(&w)
        .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    buffer.truncate(n / 2 + 1);
    let df = 1.0 / (n as f64 * uniform.dt);
    Ok(Bins {
        df,
        bins: buffer,
        gain,
        mean,
    })
}

/// One-sided amplitude spectrum of (t, y) (scaling in the module comment).
pub fn amplitude_spectrum(t: &[f64], y: &[f64], window: Window) -> Result<Spectrum, SignalError> {
    let Bins {
        df,
        bins,
        gain,
        mean,
    } = one_sided_fft(t, y, window)?;
    let n_time = t.len();
    let value = bins
        .iter()
        .enumerate()
        .map(|(k, c)| match k {
            0 => mean.abs(),
            // The Nyquist bin of an even-length record has no mirror image.
            k if 2 * k == n_time => c.norm() / gain,
            _ => 2.0 * c.norm() / gain,
        })
        .collect();
    Ok(spectrum(df, value))
}

/// Transfer function |H(f)| = |Y(f) / X(f)| from input `x` to output `y` sampled at the same
/// times `t` (004 Eq. 4: the ratio of the output and input Fourier transforms; both windowed
/// alike, means removed, bin 0 the ratio of the means). Bins where |X| is below 1e-9 of its
/// largest value carry no input and are NaN.
pub fn transfer_function(
    t: &[f64],
    x: &[f64],
    y: &[f64],
    window: Window,
) -> Result<Spectrum, SignalError> {
    let input = one_sided_fft(t, x, window)?;
    let output = one_sided_fft(t, y, window)?;
    let (df, mean_in, mean_out) = (input.df, input.mean, output.mean);
    let (input, output) = (input.bins, output.bins);
    let floor = 1e-9 * input.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let value = input
        .iter()
        .zip(&output)
        .enumerate()
        .map(|(k, (i, o))| match k {
            0 if mean_in != 0.0 => (mean_out / mean_in).abs(),
            0 => f64::NAN,
            _ if i.norm() <= floor => f64::NAN,
            _ => (o / i).norm(),
        })
        .collect();
    Ok(spectrum(df, value))
}

fn spectrum(df: f64, value: Vec<f64>) -> Spectrum {
    Spectrum {
        df,
        frequency: (0..value.len()).map(|k| k as f64 * df).collect(),
        value,
    }
}

/// Write `frequency,<name>` rows.
pub fn write_csv(path: &Path, name: &str, s: &Spectrum) -> Result<(), Error> {
    let mut text = format!("frequency,{name}\n");
    for (f, v) in s.frequency.iter().zip(&s.value) {
        text.push_str(&format!("{f:e},{v:e}\n"));
    }
    std::fs::write(path, text).map_err(|e| Error::io(format!("writing {}", path.display()), e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// n samples at dt with a small alternating jitter (non-uniform output times).
    fn jittered_times(n: usize, dt: f64) -> Vec<f64> {
        (0..n)
            .map(|k| k as f64 * dt + if k % 2 == 1 { 0.2 * dt } else { 0.0 })
            .map(|t| t.min((n - 1) as f64 * dt))
            .collect()
    }

    fn peak(s: &Spectrum) -> (f64, f64) {
        let k = (1..s.value.len())
            .max_by(|&a, &b| s.value[a].total_cmp(&s.value[b]))
            .unwrap();
        (s.frequency[k], s.value[k])
    }

    #[test]
    fn sine_on_a_bin_is_recovered() {
        // 1000 samples at 0.1 ms: df = 1/(1000 * 1e-4) = 10 Hz; 120 Hz is bin 12.
        let n = 1000;
        let dt = 1e-4;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 5.0 + 3.0 * (2.0 * PI * 120.0 * t).sin())
            .collect();
        // 12 whole periods in the n samples: the sine sits on bin 12 with no leakage, so both
        // windows read its amplitude exactly (round-off only).
        for window in [Window::Hann, Window::Rectangular] {
            let s = amplitude_spectrum(&t, &y, window).unwrap();
            let (f, a) = peak(&s);
            assert!((s.df - 10.0).abs() < 1e-9);
            assert!((f - 120.0).abs() < 1e-9, "{window:?}: {f} Hz");
            assert!((a - 3.0).abs() < 1e-9, "{window:?}: {a}");
            assert!((s.value[0] - 5.0).abs() < 1e-9); // the mean
        }
    }

    #[test]
    fn off_bin_sine_on_jittered_times_within_a_bin() {
        // 87.3 Hz, non-uniform output times: the peak lies within half a bin (df 10 Hz), and
        // the Hann scalloping loss is at most 15 % (1 - sinc-like Hann gain at half a bin).
        let t = jittered_times(1000, 1e-4);
        let y: Vec<f64> = t
            .iter()
            .map(|t| 2.0 * (2.0 * PI * 87.3 * t).sin())
            .collect();
        let s = amplitude_spectrum(&t, &y, Window::Hann).unwrap();
        let (f, a) = peak(&s);
        assert!((f - 87.3).abs() <= s.df / 2.0 + 1e-9, "{f}");
        assert!(a > 0.85 * 2.0 && a < 2.0 * 1.01, "{a}");
    }

    #[test]
    fn transfer_of_a_delayed_double_is_two() {
        // out(t) = 2 in(t - 0.5 ms): |H| = 2 at every frequency the input carries. The input
        // is a broadband burst (a Gaussian pulse of 0.2 ms) well inside the record, so the
        // delayed copy has the same windowed content; the Hann window weights the pulse and its
        // copy slightly differently (the delay is 0.5 % of the record), hence 1 %.
        let n = 2000;
        let dt = 5e-5;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let pulse = |t: f64| (-((t - 0.05) / 2e-4).powi(2)).exp();
        let x: Vec<f64> = t.iter().map(|&t| pulse(t)).collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 * pulse(t - 5e-4)).collect();
        let h = transfer_function(&t, &x, &y, Window::Rectangular).unwrap();
        // The pulse spectrum exp(-(pi f tau)^2) is above 1e-3 of its peak up to 4 kHz.
        for (f, v) in h.frequency.iter().zip(&h.value).skip(1) {
            if *f < 4000.0 {
                assert!((v - 2.0).abs() < 0.02, "{f} Hz: {v}");
            }
        }
        let hann = transfer_function(&t, &x, &y, Window::Hann).unwrap();
        let v = hann.value[(1000.0 / hann.df) as usize];
        assert!((v - 2.0).abs() < 0.02 * 2.0, "Hann at 1 kHz: {v}");
    }

    #[test]
    fn interpolation_and_errors() {
        let t = [0.0, 1.0, 3.0];
        let y = [0.0, 2.0, 6.0];
        assert_eq!(
            interpolate(&t, &y, [0.5, 2.0, 3.0].into_iter()),
            vec![1.0, 4.0, 6.0]
        );
        assert!(check_series(&[0.0, 0.0, 1.0, 2.0], &[0.0; 4], 4).is_err());
        assert!(check_series(&[0.0, 1.0], &[0.0, 1.0], 4).is_err());
        assert!(amplitude_spectrum(
            &[0.0, 1.0, 2.0, 3.0],
            &[0.0, f64::NAN, 0.0, 0.0],
            Window::Hann
        )
        .is_err());
    }
}
