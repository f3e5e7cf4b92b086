//! Frame statistics. Definitions (also printed in the report):
//! - median and percentiles: nearest rank on the sorted samples (p99 = the sample at rank
//!   ceil(0.99 n)); no interpolation.
//! - "1 % low" (`low1`): the mean of the slowest 1 % of frame times (at least one frame), in ms;
//!   "0.1 % low" (`low01`) the same with 0.1 %. As FPS: 1000 / that mean.

use serde::{Deserialize, Serialize};

/// Nearest-rank percentile `p` in [0, 100] of unsorted samples; NaN when empty.
pub fn percentile(samples: &[f64], p: f64) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

pub fn median(samples: &[f64]) -> f64 {
    percentile(samples, 50.0)
}

/// Mean of the slowest `fraction` (e.g. 0.01) of the samples, at least one sample.
pub fn low(samples: &[f64], fraction: f64) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut v = samples.to_vec();
    v.sort_by(|a, b| b.total_cmp(a));
    let k = ((fraction * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[..k].iter().sum::<f64>() / k as f64
}

/// Frame-time statistics in ms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameStats {
    pub avg: f64,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub low1: f64,
    pub low01: f64,
}

impl FrameStats {
    pub fn of(ms: &[f64]) -> FrameStats {
        let avg = if ms.is_empty() { f64::NAN } else { ms.iter().sum::<f64>() / ms.len() as f64 };
        FrameStats {
            avg,
            median: median(ms),
            min: ms.iter().copied().fold(f64::INFINITY, f64::min),
            max: ms.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            low1: low(ms, 0.01),
            low01: low(ms, 0.001),
        }
    }

    /// The same statistics as frames per second (min FPS = 1000 / max ms, and so on).
    pub fn fps(&self) -> FrameStats {
        let f = |ms: f64| 1000.0 / ms;
        FrameStats { avg: f(self.avg), median: f(self.median), min: f(self.max), max: f(self.min), low1: f(self.low1), low01: f(self.low01) }
    }
}

/// Fraction of frames where two runs of the same frames agree within `tol` (0.1 = 10 %),
/// relative to the larger of the two times.
pub fn agreement(a: &[f64], b: &[f64], tol: f64) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let ok = a.iter().zip(b).filter(|(x, y)| (*x - *y).abs() <= tol * x.max(**y)).count();
    ok as f64 / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_series() {
        // 1..=1000 ms: slowest 1 % = 991..=1000 (mean 995.5), slowest 0.1 % = 1000.
        let v: Vec<f64> = (1..=1000).rev().map(f64::from).collect();
        let s = FrameStats::of(&v);
        assert_eq!(s.low1, 995.5);
        assert_eq!(s.low01, 1000.0);
        assert_eq!(s.min, 1.0);
        assert_eq!(s.max, 1000.0);
        assert_eq!(s.avg, 500.5);
        assert_eq!(s.median, 500.0);
        assert_eq!(percentile(&v, 99.0), 990.0);
        assert_eq!(s.fps().min, 1.0);
        assert_eq!(s.fps().max, 1000.0);
    }

    #[test]
    fn small_series_use_at_least_one_frame() {
        let v = [2.0, 8.0, 4.0];
        let s = FrameStats::of(&v);
        assert_eq!(s.low1, 8.0);
        assert_eq!(s.low01, 8.0);
        assert_eq!(s.median, 4.0);
        assert_eq!(low(&[1.0, 3.0, 5.0, 7.0], 0.5), 6.0);
        assert!(FrameStats::of(&[]).avg.is_nan());
    }

    #[test]
    fn agreement_counts_frames_within_tolerance() {
        let a = [10.0, 10.0, 10.0, 10.0];
        let b = [10.5, 12.0, 9.5, 10.0];
        assert_eq!(agreement(&a, &b, 0.1), 0.75);
    }
}
