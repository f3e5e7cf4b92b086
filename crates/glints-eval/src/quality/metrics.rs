//! The image-quality metrics of `glints quality` on plain arrays (no GPU), so each can be
//! tested on synthetic inputs with known answers. Definitions: docs/quality-method.md.

/// Energy: sum of the values over the sum of the smooth BRDF's values on the mask (1 = exact).
pub fn energy(v: &[f32], smooth: &[f64], mask: &[bool]) -> f64 {
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..v.len() {
        if mask[i] {
            a += f64::from(v[i]);
            b += smooth[i];
        }
    }
    if b > 0.0 { a / b } else { f64::NAN }
}

/// Pixels where the smooth highlight is at least `frac` of its maximum on `mask`: where
/// value / smooth is a meaningful normalized intensity.
pub fn highlight_mask(smooth: &[f64], mask: &[bool], frac: f64) -> Vec<bool> {
    let mx = smooth.iter().zip(mask).filter(|(_, m)| **m).map(|(s, _)| *s).fold(0.0, f64::max);
    smooth.iter().zip(mask).map(|(s, m)| *m && *s > frac * mx && *s > 0.0).collect()
}

/// Mean and std of x = value / smooth over the mask.
pub fn normalized_stats(v: &[f32], smooth: &[f64], mask: &[bool]) -> (f64, f64) {
    let xs: Vec<f64> = (0..v.len()).filter(|&i| mask[i] && smooth[i] > 0.0).map(|i| f64::from(v[i]) / smooth[i]).collect();
    mean_std(&xs)
}

pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// Contrast: std / mean of value / smooth on the mask (0 for a smooth image; NaN if empty).
pub fn contrast(v: &[f32], smooth: &[f64], mask: &[bool]) -> f64 {
    let (m, s) = normalized_stats(v, smooth, mask);
    if m > 0.0 { s / m } else if m == 0.0 { 0.0 } else { f64::NAN }
}

/// Glints: 4-connected components of pixels with value / smooth > `threshold` on the mask.
/// Returns (count, count per unit UV area of the mask).
pub fn glint_count(v: &[f32], smooth: &[f64], mask: &[bool], uv_area: &[f32], w: usize, h: usize, threshold: f64) -> (usize, f64) {
    let on: Vec<bool> = (0..v.len()).map(|i| mask[i] && smooth[i] > 0.0 && f64::from(v[i]) > threshold * smooth[i]).collect();
    let mut seen = vec![false; v.len()];
    let mut count = 0;
    let mut stack = Vec::new();
    for s in 0..v.len() {
        if !on[s] || seen[s] {
            continue;
        }
        count += 1;
        seen[s] = true;
        stack.push(s);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if on[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
    }
    let area: f64 = (0..v.len()).filter(|&i| mask[i]).map(|i| f64::from(uv_area[i])).sum();
    (count, if area > 0.0 { count as f64 / area } else { f64::NAN })
}

/// Temporal change of one frame pair: sum |cur - prev reprojected| over sum cur, on the pixels
/// where the reprojection exists (None: not visible in the previous frame). 0 = static.
pub fn frame_change(cur: &[f32], prev: &[Option<f32>]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (c, p) in cur.iter().zip(prev) {
        if let Some(p) = p {
            num += (f64::from(*c) - f64::from(*p)).abs();
            den += f64::from(*c).abs().max(f64::from(p.abs()));
        }
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Flicker of a sequence: the mean of the frame pairs' `frame_change`.
pub fn flicker(changes: &[f64]) -> f64 {
    if changes.is_empty() { f64::NAN } else { changes.iter().sum::<f64>() / changes.len() as f64 }
}

/// Largest relative jump between consecutive entries of several statistic series
/// (each series one statistic along the zoom): max over t and s of |x_s[t] / x_s[t-1] - 1|.
/// A series whose previous value is 0 counts a jump of 0 if it stays 0, else 1.
pub fn largest_jump(series: &[Vec<f64>]) -> f64 {
    let mut j: f64 = 0.0;
    for s in series {
        for t in 1..s.len() {
            let (a, b) = (s[t - 1], s[t]);
            let d = if a.abs() > 1e-300 { (b / a - 1.0).abs() } else if b.abs() > 1e-300 { 1.0 } else { 0.0 };
            if d.is_finite() {
                j = j.max(d);
            }
        }
    }
    j
}

/// Box mean of radius r (a (2r+1)² window clipped to the image), on `valid` pixels only.
fn local_mean(v: &[f32], valid: &[bool], w: usize, h: usize, r: usize) -> Vec<f64> {
    // Summed-area tables of value and of count.
    let mut sv = vec![0.0f64; (w + 1) * (h + 1)];
    let mut sc = vec![0.0f64; (w + 1) * (h + 1)];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let (a, c) = if valid[i] { (f64::from(v[i]), 1.0) } else { (0.0, 0.0) };
            let k = (y + 1) * (w + 1) + x + 1;
            sv[k] = a + sv[k - 1] + sv[k - (w + 1)] - sv[k - (w + 1) - 1];
            sc[k] = c + sc[k - 1] + sc[k - (w + 1)] - sc[k - (w + 1) - 1];
        }
    }
    let mut out = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            let (x0, x1, y0, y1) = (x.saturating_sub(r), (x + r + 1).min(w), y.saturating_sub(r), (y + r + 1).min(h));
            let at = |t: &Vec<f64>, xx: usize, yy: usize| t[yy * (w + 1) + xx];
            let s = at(&sv, x1, y1) - at(&sv, x0, y1) - at(&sv, x1, y0) + at(&sv, x0, y0);
            let c = at(&sc, x1, y1) - at(&sc, x0, y1) - at(&sc, x1, y0) + at(&sc, x0, y0);
            out[y * w + x] = if c > 0.0 { s / c } else { 0.0 };
        }
    }
    out
}

/// In-place radix-2 complex FFT (length a power of two); `inverse` without the 1/n factor.
fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = 2.0 * std::f64::consts::PI / len as f64 * if inverse { 1.0 } else { -1.0 };
        let (wr, wi) = (ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * cr - im[b] * ci, re[b] * ci + im[b] * cr);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let ncr = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = ncr;
            }
        }
        len <<= 1;
    }
}

fn fft2(re: &mut [f64], im: &mut [f64], n: usize, inverse: bool) {
    let (mut r, mut i) = (vec![0.0; n], vec![0.0; n]);
    for y in 0..n {
        fft(&mut re[y * n..(y + 1) * n], &mut im[y * n..(y + 1) * n], inverse);
    }
    for x in 0..n {
        for y in 0..n {
            r[y] = re[y * n + x];
            i[y] = im[y * n + x];
        }
        fft(&mut r, &mut i, inverse);
        for y in 0..n {
            re[y * n + x] = r[y];
            im[y * n + x] = i[y];
        }
    }
}

/// Periodicity of the glint mask: m = [v / local_mean(v, r) > threshold] on the largest
/// centred power-of-two square of valid pixels; its circular autocorrelation (by FFT) after
/// subtracting the mean, normalized by the zero lag; the largest value at lags farther than
/// `exclude` pixels (Chebyshev) from the origin. 1 = perfectly periodic, about
/// sqrt(2 ln N / N) for N pixels of white noise, 0 for an empty or full mask.
pub fn periodicity(v: &[f32], valid: &[bool], w: usize, h: usize, r: usize, threshold: f64, exclude: usize) -> f64 {
    let lm = local_mean(v, valid, w, h, r);
    let mut n = 1;
    while n * 2 <= w.min(h) {
        n *= 2;
    }
    let (ox, oy) = ((w - n) / 2, (h - n) / 2);
    let mut re = vec![0.0; n * n];
    for y in 0..n {
        for x in 0..n {
            let i = (y + oy) * w + x + ox;
            re[y * n + x] = if valid[i] && lm[i] > 0.0 && f64::from(v[i]) > threshold * lm[i] { 1.0 } else { 0.0 };
        }
    }
    let mean = re.iter().sum::<f64>() / (n * n) as f64;
    re.iter_mut().for_each(|x| *x -= mean);
    let mut im = vec![0.0; n * n];
    fft2(&mut re, &mut im, n, false);
    for k in 0..n * n {
        re[k] = re[k] * re[k] + im[k] * im[k];
        im[k] = 0.0;
    }
    fft2(&mut re, &mut im, n, true);
    let zero = re[0];
    if zero <= 1e-12 {
        return 0.0;
    }
    let mut best: f64 = 0.0;
    for y in 0..n {
        for x in 0..n {
            let (dx, dy) = (x.min(n - x), y.min(n - y));
            if dx.max(dy) > exclude {
                best = best.max(re[y * n + x] / zero);
            }
        }
    }
    best
}

/// Seam error: relative L1 distance to the smooth BRDF, sum |v - s| / sum s, on the band along
/// the seams over the same on the pixels far from seams (1 = seams look like elsewhere).
pub fn seam_ratio(v: &[f32], smooth: &[f64], near: &[bool], away: &[bool]) -> f64 {
    let err = |m: &[bool]| {
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..v.len() {
            if m[i] {
                a += (f64::from(v[i]) - smooth[i]).abs();
                b += smooth[i];
            }
        }
        if b > 0.0 { a / b } else { f64::NAN }
    };
    err(near) / err(away)
}

/// a / b, a ratio to the reference's own value: 1 when both are 0 (like the reference), NaN
/// (null in JSON, `n/a` in the report) when only the reference is 0 or either is not finite.
pub fn ratio(a: f64, b: f64) -> f64 {
    if !a.is_finite() || !b.is_finite() {
        f64::NAN
    } else if b > 0.0 {
        a / b
    } else if a == 0.0 && b == 0.0 {
        1.0
    } else {
        f64::NAN
    }
}

/// Outliers (issue 19): the fraction of the summed value on the mask carried by its brightest
/// `frac` of pixels (at least one pixel). 1e-4 of a 512² view is 26 pixels; a smooth image gives
/// about `frac`, rare extreme glints much more. NaN when the mask is empty or sums to 0.
pub fn top_energy_fraction(v: &[f32], mask: &[bool], frac: f64) -> f64 {
    let mut xs: Vec<f64> = (0..v.len()).filter(|&i| mask[i]).map(|i| f64::from(v[i])).collect();
    let total: f64 = xs.iter().sum();
    if xs.is_empty() || total <= 0.0 {
        return f64::NAN;
    }
    let k = ((xs.len() as f64 * frac).ceil() as usize).clamp(1, xs.len());
    xs.sort_by(|a, b| b.total_cmp(a));
    xs[..k].iter().sum::<f64>() / total
}

/// The brightest pixel on the mask over the smooth lobe's brightest (1 for the smooth image
/// itself; a glint at n times the lobe's peak gives n). NaN without a positive smooth value.
pub fn peak_to_smooth(v: &[f32], smooth: &[f64], mask: &[bool]) -> f64 {
    let (mut pv, mut ps) = (0.0f64, 0.0f64);
    for i in 0..v.len() {
        if mask[i] {
            pv = pv.max(f64::from(v[i]));
            ps = ps.max(smooth[i]);
        }
    }
    if ps > 0.0 { pv / ps } else { f64::NAN }
}

/// Percentiles (nearest rank; each q in [0, 1]) of value / smooth on the mask, e.g. the 99th and
/// 99.9th inside the highlight: how bright the bright glints are relative to the lobe. NaN if empty.
pub fn normalized_percentiles(v: &[f32], smooth: &[f64], mask: &[bool], qs: &[f64]) -> Vec<f64> {
    let mut xs: Vec<f64> = (0..v.len()).filter(|&i| mask[i] && smooth[i] > 0.0).map(|i| f64::from(v[i]) / smooth[i]).collect();
    if xs.is_empty() {
        return vec![f64::NAN; qs.len()];
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    qs.iter().map(|q| xs[((q.clamp(0.0, 1.0) * n as f64).ceil() as usize).clamp(1, n) - 1]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glints_methods::rng::SplitMix64;

    fn white(n: usize, seed: u64) -> Vec<f32> {
        let mut r = SplitMix64::new(seed);
        (0..n).map(|_| r.next_f64() as f32).collect()
    }

    #[test]
    fn periodic_dots_score_high_and_white_noise_low() {
        // A dot every 8 pixels on a flat background: the mask repeats exactly, so the
        // autocorrelation at lag (8, 0) equals the zero lag (1.0). White noise of the same size:
        // about sqrt(2 ln N / N) = 0.034 for N = 128². Would catch a wrong FFT, a missing mean
        // subtraction (the constant would correlate everywhere) or the origin not excluded.
        let (w, h) = (128, 128);
        let valid = vec![true; w * h];
        let dots: Vec<f32> = (0..w * h).map(|i| if (i % w) % 8 == 3 && (i / w) % 8 == 5 { 50.0 } else { 1.0 }).collect();
        let p = periodicity(&dots, &valid, w, h, 8, 3.0, 2);
        assert!(p > 0.99, "periodic pattern scored {p}");
        // Sparse random glints: 2 % of pixels 50x brighter.
        let mut r = SplitMix64::new(7);
        let noise: Vec<f32> = (0..w * h).map(|_| if r.next_f64() < 0.02 { 50.0 } else { 1.0 }).collect();
        let q = periodicity(&noise, &valid, w, h, 8, 3.0, 2);
        assert!(q < 0.12, "white noise scored {q}");
        // A grid with one period of 20 pixels (not dividing the FFT size) is still found.
        let grid: Vec<f32> = (0..w * h).map(|i| if (i % w) % 20 == 0 && (i / w) % 20 == 0 { 50.0 } else { 1.0 }).collect();
        assert!(periodicity(&grid, &valid, w, h, 8, 3.0, 2) > 0.5);
    }

    #[test]
    fn static_sequence_has_zero_flicker_and_a_known_change_is_measured() {
        let a = white(1000, 1);
        let prev: Vec<Option<f32>> = a.iter().map(|x| Some(*x)).collect();
        assert_eq!(frame_change(&a, &prev), 0.0);
        assert_eq!(flicker(&[0.0, 0.0]), 0.0);
        // Every pixel doubled: |2x - x| / max(2x, x) = 1/2.
        let b: Vec<f32> = a.iter().map(|x| 2.0 * x).collect();
        assert!((frame_change(&b, &prev) - 0.5).abs() < 1e-9);
        // Pixels without a reprojection do not count.
        let none = vec![None; 1000];
        assert_eq!(frame_change(&b, &none), 0.0);
    }

    #[test]
    fn known_contrast_of_a_known_distribution() {
        // Exponential samples (inverse CDF): std / mean = 1. Uniform in [0, 1): (1/sqrt 12) / (1/2) = 0.577.
        let n = 200_000;
        let mut r = SplitMix64::new(3);
        let e: Vec<f32> = (0..n).map(|_| (-(1.0 - r.next_f64()).ln()) as f32).collect();
        let smooth = vec![2.0; n]; // dividing by a constant must not change the contrast
        let all = vec![true; n];
        let c = contrast(&e, &smooth, &all);
        assert!((c - 1.0).abs() < 0.02, "exponential contrast {c}");
        let u = white(n, 4);
        let cu = contrast(&u, &smooth, &all);
        assert!((cu - 0.57735).abs() < 0.01, "uniform contrast {cu}");
        assert_eq!(contrast(&[3.0; 10], &[1.0; 10], &[true; 10]), 0.0);
        // Energy: the values are 1/2 of the smooth on average.
        assert!((energy(&u, &vec![1.0; n], &all) - 0.5).abs() < 0.01);
    }

    #[test]
    fn glint_count_counts_components() {
        // Three blobs: one pixel, a 2x2 square and an L; threshold 3 over smooth 1.
        let (w, h) = (10, 10);
        let mut v = vec![1.0f32; w * h];
        for (x, y) in [(1, 1), (5, 5), (6, 5), (5, 6), (6, 6), (8, 1), (8, 2), (9, 2)] {
            v[y * w + x] = 10.0;
        }
        let s = vec![1.0; w * h];
        let (n, per) = glint_count(&v, &s, &vec![true; w * h], &vec![0.01; w * h], w, h, 3.0);
        assert_eq!(n, 3);
        assert!((per - 3.0).abs() < 1e-6, "per area {per}"); // 100 pixels x 0.01 UV²
    }

    #[test]
    fn a_known_jump_is_found() {
        // Smooth drift of 1 % per frame, one 30 % pop at frame 5 in the second statistic.
        let a: Vec<f64> = (0..10).map(|t| 1.0 + 0.01 * t as f64).collect();
        let mut b: Vec<f64> = (0..10).map(|t| 2.0 * (1.0 + 0.005 * t as f64)).collect();
        for x in b.iter_mut().skip(5) {
            *x *= 1.3;
        }
        let j = largest_jump(&[a.clone(), b]);
        assert!((j - (1.3 * 1.025 / 1.02 - 1.0)).abs() < 1e-9, "jump {j}");
        assert!(largest_jump(&[a]) < 0.0101);
    }

    #[test]
    fn seam_ratio_sees_a_dark_seam() {
        let s = vec![1.0; 100];
        let mut v = vec![1.1f32; 100];
        let near: Vec<bool> = (0..100).map(|i| i < 10).collect();
        let away: Vec<bool> = (0..100).map(|i| i >= 20).collect();
        assert!((seam_ratio(&v, &s, &near, &away) - 1.0).abs() < 1e-6);
        for x in v.iter_mut().take(10) {
            *x = 0.0;
        }
        assert!((seam_ratio(&v, &s, &near, &away) - 10.0).abs() < 1e-4);
    }
    #[test]
    fn outlier_measures_have_known_answers() {
        // 9 999 pixels of value 1 and one of 9 999: the brightest 0.01 % (1 pixel) carries half.
        let mut v = vec![1.0f32; 9_999];
        v.push(9_999.0);
        let mask = vec![true; v.len()];
        assert!((top_energy_fraction(&v, &mask, 1e-4) - 0.5).abs() < 1e-12);
        // A flat image: the top 0.01 % carries 0.01 % (rounded up to whole pixels).
        let flat = vec![2.0f32; 20_000];
        assert!((top_energy_fraction(&flat, &vec![true; 20_000], 1e-4) - 1e-4).abs() < 1e-12);
        // Masked-out pixels do not count: without the bright one, flat.
        let mut m2 = mask.clone();
        m2[9_999] = false;
        assert!((top_energy_fraction(&v, &m2, 1e-4) - 1.0 / 9_999.0).abs() < 1e-12);
        assert!(top_energy_fraction(&v, &vec![false; v.len()], 1e-4).is_nan());
        // Peak over the smooth peak: the bright pixel over the smooth maximum 4.
        let mut smooth = vec![2.0f64; v.len()];
        smooth[3] = 4.0;
        assert!((peak_to_smooth(&v, &smooth, &mask) - 9_999.0 / 4.0).abs() < 1e-9);
        assert!((peak_to_smooth(&v, &smooth, &m2) - 1.0 / 4.0).abs() < 1e-12);
        // Percentiles of value/smooth: 1..=1000 over smooth 1; nearest rank.
        let ramp: Vec<f32> = (1..=1000).map(|i| i as f32).collect();
        let p = normalized_percentiles(&ramp, &vec![1.0; 1000], &vec![true; 1000], &[0.5, 0.99, 0.999, 1.0]);
        assert_eq!(p, vec![500.0, 990.0, 999.0, 1000.0]);
        // Divided by the smooth value per pixel.
        let p2 = normalized_percentiles(&ramp, &vec![2.0; 1000], &vec![true; 1000], &[0.99]);
        assert_eq!(p2, vec![495.0]);
        assert!(normalized_percentiles(&ramp, &vec![1.0; 1000], &vec![false; 1000], &[0.99])[0].is_nan());
    }
}
