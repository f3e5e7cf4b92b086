//! Small PNG plots drawn with `image` and the 8x8 bitmap font of `font8x8` (no font files,
//! no system libraries): grouped bars and line series with axes, ticks and a legend.

use anyhow::{Result, anyhow};
use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};
use std::path::Path;

const W: u32 = 960;
const H: u32 = 540;
const L: i32 = 80; // plot area margins
const R: i32 = 220;
const T: i32 = 40;
const B: i32 = 60;
const BG: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([30, 30, 30]);
const GRID: Rgb<u8> = Rgb([225, 225, 225]);

/// Distinct colours for series (Tableau 10).
pub const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
    [140, 86, 75], [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207],
];

fn put(img: &mut RgbImage, x: i32, y: i32, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

fn text(img: &mut RgbImage, x: i32, y: i32, c: Rgb<u8>, s: &str) {
    for (i, ch) in s.chars().enumerate() {
        let g = font8x8::BASIC_FONTS.get(ch).or_else(|| font8x8::BASIC_FONTS.get('?')).unwrap_or([0; 8]);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    put(img, x + 8 * i as i32 + col, y + row as i32, c);
                }
            }
        }
    }
}

fn text_w(s: &str) -> i32 {
    8 * s.chars().count() as i32
}

fn rect(img: &mut RgbImage, x0: i32, y0: i32, x1: i32, y1: i32, c: Rgb<u8>) {
    for y in y0.min(y1)..=y0.max(y1) {
        for x in x0.min(x1)..=x0.max(x1) {
            put(img, x, y, c);
        }
    }
}

fn line(img: &mut RgbImage, (x0, y0): (i32, i32), (x1, y1): (i32, i32), c: Rgb<u8>, thick: i32) {
    let n = (x1 - x0).abs().max((y1 - y0).abs()).max(1);
    for i in 0..=n {
        let x = x0 + (x1 - x0) * i / n;
        let y = y0 + (y1 - y0) * i / n;
        rect(img, x - thick / 2, y - thick / 2, x + (thick - 1) / 2, y + (thick - 1) / 2, c);
    }
}

/// A "nice" tick step for the range [0, max].
fn step(max: f64) -> f64 {
    let raw = max / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p)
}

fn fmt_tick(v: f64) -> String {
    if v.fract() == 0.0 || v.abs() >= 100.0 { format!("{v:.0}") } else if v.abs() >= 1.0 { format!("{v:.1}") } else { format!("{v:.3}") }
}

struct Frame {
    img: RgbImage,
    ymax: f64,
}

impl Frame {
    fn new(title: &str, y_label: &str, ymax: f64) -> Frame {
        let mut img = RgbImage::from_pixel(W, H, BG);
        let ymax = if ymax.is_finite() && ymax > 0.0 { ymax } else { 1.0 };
        let st = step(ymax);
        let ymax = (ymax / st).ceil() * st;
        text(&mut img, L, 12, INK, title);
        text(&mut img, 8, T - 16, INK, y_label);
        let mut f = Frame { img, ymax };
        let mut v = 0.0;
        while v <= ymax + 1e-9 {
            let y = f.y(v);
            line(&mut f.img, (L, y), (W as i32 - R, y), GRID, 1);
            let s = fmt_tick(v);
            text(&mut f.img, L - 6 - text_w(&s), y - 4, INK, &s);
            v += st;
        }
        line(&mut f.img, (L, T), (L, H as i32 - B), INK, 1);
        line(&mut f.img, (L, H as i32 - B), (W as i32 - R, H as i32 - B), INK, 1);
        f
    }
    fn y(&self, v: f64) -> i32 {
        let h = (H as i32 - B - T) as f64;
        (H as i32 - B) - (v / self.ymax * h).round() as i32
    }
    fn legend(&mut self, names: &[String]) {
        for (i, n) in names.iter().enumerate() {
            let y = T + 16 * i as i32;
            let c = Rgb(PALETTE[i % PALETTE.len()]);
            rect(&mut self.img, W as i32 - R + 12, y, W as i32 - R + 22, y + 8, c);
            text(&mut self.img, W as i32 - R + 28, y, INK, n);
        }
    }
    fn save(self, path: &Path) -> Result<()> {
        glints_render::output::save_image(path, &image::DynamicImage::ImageRgb8(self.img), image::ImageFormat::Png).map_err(|e| anyhow!("{e}"))
    }
}

/// Grouped bars: `values[s][g]` is series s in group g (None: not measured).
pub fn bars(path: &Path, title: &str, y_label: &str, groups: &[String], series: &[String], values: &[Vec<Option<f64>>]) -> Result<()> {
    let ymax = values.iter().flatten().flatten().copied().fold(0.0, f64::max);
    let mut f = Frame::new(title, y_label, ymax);
    let pw = (W as i32 - R - L) as f64;
    let gw = pw / groups.len().max(1) as f64;
    let bw = (gw * 0.8 / series.len().max(1) as f64).max(1.0);
    for (g, name) in groups.iter().enumerate() {
        let x0 = L as f64 + g as f64 * gw + gw * 0.1;
        for (s, vals) in values.iter().enumerate() {
            if let Some(Some(v)) = vals.get(g) {
                let xa = (x0 + s as f64 * bw) as i32;
                let xb = (x0 + (s + 1) as f64 * bw) as i32 - 2;
                let y = f.y(*v);
                rect(&mut f.img, xa, y, xb.max(xa), H as i32 - B - 1, Rgb(PALETTE[s % PALETTE.len()]));
            }
        }
        let cx = (L as f64 + (g as f64 + 0.5) * gw) as i32;
        text(&mut f.img, cx - text_w(name) / 2, H as i32 - B + 10, INK, name);
    }
    f.legend(series);
    f.save(path)
}

/// Line series over x (`log2_x`: x axis in log2, for light counts).
pub fn lines(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[(String, Vec<(f64, f64)>)], log2_x: bool) -> Result<()> {
    let ymax = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let tx = |x: f64| if log2_x { x.max(1e-9).log2() } else { x };
    let xs: Vec<f64> = series.iter().flat_map(|(_, p)| p.iter().map(|q| tx(q.0))).collect();
    let (xmin, xmax) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let (xmin, xmax) = if xmin.is_finite() && xmax > xmin { (xmin, xmax) } else { (0.0, 1.0) };
    let mut f = Frame::new(title, y_label, ymax);
    let px = |x: f64| L + ((tx(x) - xmin) / (xmax - xmin) * (W as i32 - R - L) as f64).round() as i32;
    // x ticks: the distinct x values when few, else 6 even ticks.
    let mut ux: Vec<f64> = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)).collect();
    ux.sort_by(f64::total_cmp);
    ux.dedup();
    let ticks: Vec<f64> = if ux.len() <= 12 { ux } else { (0..=5).map(|i| { let t = xmin + (xmax - xmin) * i as f64 / 5.0; if log2_x { t.exp2() } else { t } }).collect() };
    for t in ticks {
        let x = px(t);
        line(&mut f.img, (x, H as i32 - B), (x, H as i32 - B + 4), INK, 1);
        let s = fmt_tick(t);
        text(&mut f.img, x - text_w(&s) / 2, H as i32 - B + 10, INK, &s);
    }
    text(&mut f.img, (W as i32 - R + L) / 2 - text_w(x_label) / 2, H as i32 - B + 28, INK, x_label);
    for (s, (_, pts)) in series.iter().enumerate() {
        let c = Rgb(PALETTE[s % PALETTE.len()]);
        let mut prev: Option<(i32, i32)> = None;
        for &(x, y) in pts {
            if !y.is_finite() {
                prev = None;
                continue;
            }
            let p = (px(x), f.y(y));
            if let Some(q) = prev {
                line(&mut f.img, q, p, c, 2);
            }
            if pts.len() <= 32 {
                rect(&mut f.img, p.0 - 2, p.1 - 2, p.0 + 2, p.1 + 2, c);
            }
            prev = Some(p);
        }
    }
    let names: Vec<String> = series.iter().map(|(n, _)| n.clone()).collect();
    f.legend(&names);
    f.save(path)
}
