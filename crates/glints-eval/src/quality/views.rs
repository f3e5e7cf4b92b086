//! Views of `glints quality`: a mesh, a pinhole camera and one light, turned into one surface
//! record per pixel (the `GlintSurface` of the method contract, plus wi and the irradiance).
//!
//! The records come from a small CPU rasterizer: per pixel, the nearest triangle hit by the ray
//! through the pixel centre (Möller–Trumbore); UV, object position and their per-pixel
//! derivatives from the rays through the centres one pixel to the right and one pixel down,
//! intersected with the SAME triangle's plane (barycentrics extrapolated), which is what a
//! rasterizer's quad derivatives give inside a triangle. Shading normal and tangent are
//! interpolated from the vertices. Object space = world space (identity model matrix).
//! Method and reference read the same records, so they see exactly the same inputs.

use glam::Vec3;
use glints_methods::reference::{self as cpu, Dist};
use glints_render::mesh::{Mesh, Vertex};

/// vec4s per record (layout in kernel.rs, READ_RECORD and READ_AREA; vec4 13 is
/// GlintSurface.slope_cov, the normal map's filtered slope covariance of the `Bump` views).
pub const RECORD_VEC4: u32 = 14;

#[derive(Clone, Copy, Debug, Default)]
pub struct Record(pub [[f32; 4]; RECORD_VEC4 as usize]);

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Position (world) and intensity (W/sr): irradiance I / d².
    Point { pos: Vec3, intensity: f32 },
    /// Direction toward the light (unit) and irradiance (W/m²).
    Directional { to_light: Vec3, irradiance: f32 },
    /// An area light (issue 20), world space: `shape` the contract's AREA_* (0 rect, 1 disk,
    /// 2 sphere), corners centre ± ex ± ey (rect), centre + cos t ex + sin t ey (disk, |ex| =
    /// |ey| = radius), or the ball of `radius` (sphere); rect and disk emit toward cross(ex,
    /// ey). `radiance` W m⁻² sr⁻¹.
    Area { shape: u32, center: Vec3, ex: Vec3, ey: Vec3, radius: f32, radiance: f32 },
}

impl Light {
    /// A square rect light of side `size` (m) at `center` facing `toward`, or a sphere of radius
    /// `size`, emitting `power` W (radiance power / (π area), scene-format.md's convention).
    pub fn area(kind: &str, size: f32, center: Vec3, toward: Vec3, power: f32) -> Option<Light> {
        let pi = std::f32::consts::PI;
        match kind {
            "rect" => {
                let n = (toward - center).normalize();
                let up = if n.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
                let ey = (up - n * n.dot(up)).normalize() * (0.5 * size);
                let ex = ey.cross(n).normalize() * (0.5 * size);
                Some(Light::Area { shape: 0, center, ex, ey, radius: 0.0, radiance: power / (pi * size * size) })
            }
            "sphere" => Some(Light::Area { shape: 2, center, ex: Vec3::ZERO, ey: Vec3::ZERO, radius: size, radiance: power / (4.0 * pi * pi * size * size) }),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y_deg: f32,
}

impl Camera {
    /// Orbit around `target`: yaw about +y, pitch above the xz plane (degrees), like the renderer's.
    pub fn orbit(target: Vec3, yaw_deg: f32, pitch_deg: f32, distance: f32, fov_y_deg: f32) -> Camera {
        let (y, p) = (yaw_deg.to_radians(), pitch_deg.to_radians());
        Camera { eye: target + distance * Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos()), target, fov_y_deg }
    }

    fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let f = (self.target - self.eye).normalize();
        let up = if f.y.abs() > 0.999 { Vec3::Z } else { Vec3::Y };
        let r = f.cross(up).normalize();
        (r, r.cross(f), f)
    }

    /// Unit ray direction through continuous pixel coordinates (x right, y down; centres at +0.5).
    pub fn ray(&self, w: u32, h: u32, x: f32, y: f32) -> Vec3 {
        let (r, u, f) = self.basis();
        let t = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = w as f32 / h as f32;
        let nx = (2.0 * x / w as f32 - 1.0) * t * aspect;
        let ny = (1.0 - 2.0 * y / h as f32) * t;
        (f + nx * r + ny * u).normalize()
    }

    /// Continuous pixel coordinates of a world point (None behind the camera).
    pub fn project(&self, w: u32, h: u32, p: Vec3) -> Option<(f32, f32)> {
        let (r, u, f) = self.basis();
        let d = p - self.eye;
        let z = d.dot(f);
        if z <= 1e-6 {
            return None;
        }
        let t = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = w as f32 / h as f32;
        let nx = d.dot(r) / z / (t * aspect);
        let ny = d.dot(u) / z / t;
        Some(((nx + 1.0) * 0.5 * w as f32, (1.0 - ny) * 0.5 * h as f32))
    }
}

/// What the metrics need of a pixel besides the rendered value.
#[derive(Clone, Copy, Debug, Default)]
pub struct PixelInfo {
    pub valid: bool,
    pub tri: u32,
    pub pos: [f32; 3],
    pub uv: [f32; 2],
    /// UV area of the pixel, |det [duv_dx duv_dy]|.
    pub uv_area: f32,
    /// |dpos_dx| + |dpos_dy|: the pixel's size on the surface (object units).
    pub dpos: f32,
    /// |duv_dx| + |duv_dy|.
    pub duv: f32,
}

pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub records: Vec<Record>,
    pub pixels: Vec<PixelInfo>,
}

/// The smooth material the metrics compare with (the reference's NDF and alpha).
#[derive(Clone, Copy, Debug)]
pub struct Smooth {
    pub dist: Dist,
    pub alpha: [f64; 2],
    pub f0: f64,
}

/// A plane y = 0, |x|, |z| <= half, facing +y, with uv = (x, z) * uv_per_unit (u along +x, v along +z).
pub fn big_plane(half: f32, uv_per_unit: f32) -> Mesh {
    let corners = [(-half, -half), (half, -half), (half, half), (-half, half)];
    let vertices = corners
        .iter()
        .map(|&(x, z)| Vertex { position: [x, 0.0, z], normal: [0.0, 1.0, 0.0], uv: [x * uv_per_unit, z * uv_per_unit], tangent: [1.0, 0.0, 0.0, -1.0] })
        .collect();
    Mesh { vertices, indices: vec![0, 2, 1, 0, 3, 2] }
}

/// A procedural normal map for the normal-mapped orbit (issue 23: LEAN mapping, Chermain et
/// al. 2021 §6): tangent-space slopes s = (A cos(2 pi f_u u), A cos(2 pi f_v v)) (the normal map
/// of the height field A (sin(2 pi f_u u) / (2 pi f_u) + sin(2 pi f_v v) / (2 pi f_v)) in UV
/// units). Each pixel gets what a normal map filtered over its footprint gives (`filtered`):
/// the mean slope (its shading normal) and the slopes' covariance (GlintSurface.slope_cov),
/// both exact over the pixel's UV parallelogram (the box of duv_dx, duv_dy), in closed form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Slope amplitude A (tan of the largest tilt).
    pub amplitude: f32,
    /// Frequencies (f_u, f_v), periods per UV unit.
    pub freq: [f32; 2],
}

/// sin(x) / x.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-6 { 1.0 - x * x / 6.0 } else { x.sin() / x }
}

/// Mean of cos(c + a p + b q) over a, b uniform in [-1/2, 1/2].
fn box_cos(c: f64, p: f64, q: f64) -> f64 {
    c.cos() * sinc(0.5 * p) * sinc(0.5 * q)
}

impl Bump {
    /// The normal-mapped sphere's bumps: slopes up to 0.2 (11 degrees), 160 x 80 periods over
    /// the UV square (on the unit sphere at 128 px in the quality view, about 2 pixels a period
    /// at the silhouette's centre; 8 at 512 px).
    pub const SPHERE: Bump = Bump { amplitude: 0.2, freq: [160.0, 80.0] };

    /// The slope at `uv`.
    pub fn slope(&self, uv: [f32; 2]) -> [f32; 2] {
        let tau = std::f32::consts::TAU;
        [self.amplitude * (tau * self.freq[0] * uv[0]).cos(), self.amplitude * (tau * self.freq[1] * uv[1]).cos()]
    }

    /// Mean slope and slope covariance (var_x, var_y, cov_xy) over the pixel footprint
    /// uv + a duv_dx + b duv_dy, a, b uniform in [-1/2, 1/2]: with X = 2 pi f_u u, Y = 2 pi f_v v
    /// (linear in a, b), E[s_x] = A E[cos X], E[s_x^2] = A^2 (1 + E[cos 2X]) / 2 and
    /// E[s_x s_y] = A^2 (E[cos(X + Y)] + E[cos(X - Y)]) / 2, each E[cos] a product of sincs.
    pub fn filtered(&self, uv: [f32; 2], duv_dx: [f32; 2], duv_dy: [f32; 2]) -> ([f32; 2], [f32; 3]) {
        let tau = std::f64::consts::TAU;
        let a = f64::from(self.amplitude);
        let (fu, fv) = (tau * f64::from(self.freq[0]), tau * f64::from(self.freq[1]));
        let x = [fu * f64::from(uv[0]), fu * f64::from(duv_dx[0]), fu * f64::from(duv_dy[0])];
        let y = [fv * f64::from(uv[1]), fv * f64::from(duv_dx[1]), fv * f64::from(duv_dy[1])];
        let e = |k: f64, l: f64| box_cos(k * x[0] + l * y[0], k * x[1] + l * y[1], k * x[2] + l * y[2]);
        let (mx, my) = (a * e(1.0, 0.0), a * e(0.0, 1.0));
        let (sxx, syy) = (0.5 * a * a * (1.0 + e(2.0, 0.0)), 0.5 * a * a * (1.0 + e(0.0, 2.0)));
        let sxy = 0.5 * a * a * (e(1.0, 1.0) + e(1.0, -1.0));
        let cov = [(sxx - mx * mx).max(0.0), (syy - my * my).max(0.0), sxy - mx * my];
        let ok = |v: f64| if v.is_finite() { v as f32 } else { 0.0 };
        ([ok(mx), ok(my)], cov.map(ok))
    }
}

/// Ray-triangle intersection without bounds (t, b1, b2), or None if parallel.
fn plane_hit(o: Vec3, d: Vec3, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - p0;
    let u = tv.dot(pv) * inv;
    let qv = tv.cross(e1);
    let v = d.dot(qv) * inv;
    let t = e2.dot(qv) * inv;
    Some((t, u, v))
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

/// Rasterizes `mesh` for `camera` and `light` at w x h: one record per pixel.
pub fn render_records(mesh: &Mesh, camera: &Camera, light: &Light, w: u32, h: u32) -> Frame {
    render_records_bumped(mesh, camera, light, w, h, None)
}

/// [`render_records`], with the procedural normal map `bump` (if any) filtered over each
/// pixel's footprint: the shading normal tilted by the mean slope (the tangent re-orthogonalized
/// to it), the slope covariance in vec4 13 (GlintSurface.slope_cov). GlintSurface.dn stays the
/// vertex normal's derivatives (as in the renderer), projected on the shading frame.
pub fn render_records_bumped(mesh: &Mesh, camera: &Camera, light: &Light, w: u32, h: u32, bump: Option<&Bump>) -> Frame {
    let n = (w * h) as usize;
    let mut depth = vec![f32::INFINITY; n];
    let mut tri = vec![u32::MAX; n];
    let eye = camera.eye;
    for (ti, t) in mesh.indices.chunks_exact(3).enumerate() {
        let p = [v3(mesh.vertices[t[0] as usize].position), v3(mesh.vertices[t[1] as usize].position), v3(mesh.vertices[t[2] as usize].position)];
        // Screen bounding box; a triangle reaching behind the camera (the large plane) is
        // tested against every pixel (the ray test below decides).
        let (x0, x1, y0, y1) = match p.iter().map(|&q| camera.project(w, h, q)).collect::<Option<Vec<_>>>() {
            Some(s) => (
                s.iter().map(|a| a.0).fold(f32::INFINITY, f32::min).floor().max(0.0) as i64,
                s.iter().map(|a| a.0).fold(f32::NEG_INFINITY, f32::max).ceil().min(w as f32) as i64,
                s.iter().map(|a| a.1).fold(f32::INFINITY, f32::min).floor().max(0.0) as i64,
                s.iter().map(|a| a.1).fold(f32::NEG_INFINITY, f32::max).ceil().min(h as f32) as i64,
            ),
            None => (0, i64::from(w), 0, i64::from(h)),
        };
        for y in y0..y1 {
            for x in x0..x1 {
                let d = camera.ray(w, h, x as f32 + 0.5, y as f32 + 0.5);
                if let Some((tt, b1, b2)) = plane_hit(eye, d, p[0], p[1], p[2])
                    && b1 >= 0.0
                    && b2 >= 0.0
                    && b1 + b2 <= 1.0
                    && tt > 0.0
                {
                    let i = y as usize * w as usize + x as usize;
                    if tt < depth[i] {
                        depth[i] = tt;
                        tri[i] = ti as u32;
                    }
                }
            }
        }
    }
    let mut records = vec![Record::default(); n];
    let mut pixels = vec![PixelInfo::default(); n];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if tri[i] == u32::MAX {
                continue;
            }
            let t = &mesh.indices[3 * tri[i] as usize..3 * tri[i] as usize + 3];
            let vs = [mesh.vertices[t[0] as usize], mesh.vertices[t[1] as usize], mesh.vertices[t[2] as usize]];
            let p = [v3(vs[0].position), v3(vs[1].position), v3(vs[2].position)];
            let at = |fx: f32, fy: f32| {
                let d = camera.ray(w, h, fx, fy);
                plane_hit(eye, d, p[0], p[1], p[2]).map(|(tt, b1, b2)| (tt, d, [1.0 - b1 - b2, b1, b2]))
            };
            let (Some((tt, dir, bc)), Some((_, _, bx)), Some((_, _, by))) = (at(x as f32 + 0.5, y as f32 + 0.5), at(x as f32 + 1.5, y as f32 + 0.5), at(x as f32 + 0.5, y as f32 + 1.5)) else {
                continue;
            };
            let uv = |b: [f32; 3]| -> [f32; 2] { [0, 1].map(|k| b[0] * vs[0].uv[k] + b[1] * vs[1].uv[k] + b[2] * vs[2].uv[k]) };
            let pos = |b: [f32; 3]| b[0] * p[0] + b[1] * p[1] + b[2] * p[2];
            let (uv0, uvx, uvy) = (uv(bc), uv(bx), uv(by));
            let duv_dx = [uvx[0] - uv0[0], uvx[1] - uv0[1]];
            let duv_dy = [uvy[0] - uv0[0], uvy[1] - uv0[1]];
            let p0 = pos(bc);
            let dpx = pos(bx) - p0;
            let dpy = pos(by) - p0;
            let normal_at = |b: [f32; 3]| (b[0] * v3(vs[0].normal) + b[1] * v3(vs[1].normal) + b[2] * v3(vs[2].normal)).normalize();
            let nrm = normal_at(bc);
            // The unit normal's change to the neighbouring pixels (GlintSurface.dn, below).
            let (dnx, dny) = (normal_at(bx) - nrm, normal_at(by) - nrm);
            let tg = bc[0] * Vec3::new(vs[0].tangent[0], vs[0].tangent[1], vs[0].tangent[2]) + bc[1] * Vec3::new(vs[1].tangent[0], vs[1].tangent[1], vs[1].tangent[2]) + bc[2] * Vec3::new(vs[2].tangent[0], vs[2].tangent[1], vs[2].tangent[2]);
            let tg = (tg - nrm * nrm.dot(tg)).normalize();
            let bt = vs[0].tangent[3].signum() * nrm.cross(tg);
            if !nrm.is_finite() || !tg.is_finite() {
                continue;
            }
            let mut slope_cov = [0.0f32; 3];
            let (nrm, tg, bt) = match bump {
                None => (nrm, tg, bt),
                Some(bm) => {
                    // The filtered normal map: n ~ (-s_x, -s_y, 1) in the frame (t, b, n).
                    let (mu, c) = bm.filtered(uv0, duv_dx, duv_dy);
                    slope_cov = c;
                    let n2 = (nrm - mu[0] * tg - mu[1] * bt).normalize();
                    let t2 = (tg - n2 * n2.dot(tg)).normalize();
                    (n2, t2, vs[0].tangent[3].signum() * n2.cross(t2))
                }
            };
            let wo = -dir;
            let tan = |v: Vec3| Vec3::new(v.dot(tg), v.dot(bt), v.dot(nrm));
            let (wi, e) = match *light {
                Light::Point { pos: lp, intensity } => {
                    let l = lp - p0;
                    let d2 = l.length_squared().max(1e-12);
                    (l / d2.sqrt(), intensity / d2)
                }
                Light::Directional { to_light, irradiance } => (to_light.normalize(), irradiance),
                Light::Area { center, radiance, .. } => ((center - p0).normalize(), radiance),
            };
            let (wo_t, wi_t) = (tan(wo), tan(wi));
            let r = &mut records[i].0;
            if let Light::Area { shape, center, ex, ey, radius, .. } = *light {
                // The contract's AreaLight in this point's tangent frame; a mirrored frame
                // (bitangent sign -1) swaps ex and ey to keep the emitting side (as the
                // renderer's area_light_local does).
                let (ex, ey) = if tg.cross(bt).dot(nrm) < 0.0 { (ey, ex) } else { (ex, ey) };
                let (c, x, y) = (tan(center - p0), tan(ex), tan(ey));
                r[10] = [c.x, c.y, c.z, shape as f32];
                r[11] = [x.x, x.y, x.z, radius];
                r[12] = [y.x, y.y, y.z, 0.0];
            }
            let is_area = if matches!(light, Light::Area { .. }) { 1.0 } else { 0.0 };
            r[0] = [uv0[0], uv0[1], duv_dx[0], duv_dx[1]];
            r[1] = [duv_dy[0], duv_dy[1], tt, 1.0];
            r[2] = [p0.x, p0.y, p0.z, e];
            // The w of vec4s 3-6: GlintSurface.dn, the unit normal's screen derivatives in the
            // tangent frame (dn/dx . t, dn/dx . b, dn/dy . t, dn/dy . b); 0 where not finite.
            let dn = [dnx.dot(tg), dnx.dot(bt), dny.dot(tg), dny.dot(bt)].map(|x| if x.is_finite() { x } else { 0.0 });
            r[3] = [dpx.x, dpx.y, dpx.z, dn[0]];
            r[4] = [dpy.x, dpy.y, dpy.z, dn[1]];
            r[5] = [tg.x, tg.y, tg.z, dn[2]];
            r[6] = [bt.x, bt.y, bt.z, dn[3]];
            r[7] = [nrm.x, nrm.y, nrm.z, 0.0];
            r[8] = [wo_t.x, wo_t.y, wo_t.z, 0.0];
            r[9] = [wi_t.x, wi_t.y, wi_t.z, is_area];
            r[13] = [slope_cov[0], slope_cov[1], slope_cov[2], 0.0];
            pixels[i] = PixelInfo {
                valid: true,
                tri: tri[i],
                pos: p0.into(),
                uv: uv0,
                uv_area: (duv_dx[0] * duv_dy[1] - duv_dx[1] * duv_dy[0]).abs(),
                dpos: dpx.length() + dpy.length(),
                duv: (duv_dx[0].hypot(duv_dx[1])) + duv_dy[0].hypot(duv_dy[1]),
            };
        }
    }
    Frame { width: w, height: h, camera: *camera, records, pixels }
}

/// The smooth BRDF's value f cos E per pixel (CPU reference in f64; 0 off the mesh).
pub fn smooth_values(f: &Frame, s: &Smooth) -> Vec<f64> {
    f.records
        .iter()
        .zip(&f.pixels)
        .map(|(r, p)| {
            if !p.valid {
                return 0.0;
            }
            let v = |k: usize| [f64::from(r.0[k][0]), f64::from(r.0[k][1]), f64::from(r.0[k][2])];
            let x = cpu::specular_cos(s.dist, cpu::normalize(v(9)), cpu::normalize(v(8)), s.alpha[0], s.alpha[1], s.f0) * f64::from(r.0[2][3]);
            if x.is_finite() { x } else { 0.0 }
        })
        .collect()
}

/// Pixels next to a UV seam: a neighbour on the same surface (positions within 3 pixel sizes)
/// whose UV differs by more than 8 pixel UV steps (and 0.02 UV). Returns the mask dilated by
/// `band` pixels, and the mask of pixels farther than `away` pixels from every seam pixel.
pub fn seam_masks(f: &Frame, band: i32, away: i32) -> (Vec<bool>, Vec<bool>) {
    let (w, h) = (f.width as i32, f.height as i32);
    let mut seam = vec![false; (w * h) as usize];
    let idx = |x: i32, y: i32| (y * w + x) as usize;
    for y in 0..h {
        for x in 0..w {
            let p = f.pixels[idx(x, y)];
            if !p.valid {
                continue;
            }
            for (dx, dy) in [(1, 0), (0, 1)] {
                let (qx, qy) = (x + dx, y + dy);
                if qx >= w || qy >= h {
                    continue;
                }
                let q = f.pixels[idx(qx, qy)];
                if !q.valid {
                    continue;
                }
                let dp = (v3(p.pos) - v3(q.pos)).length();
                let duv = (p.uv[0] - q.uv[0]).hypot(p.uv[1] - q.uv[1]);
                if dp < 3.0 * p.dpos && duv > (8.0 * p.duv).max(0.02) {
                    seam[idx(x, y)] = true;
                    seam[idx(qx, qy)] = true;
                }
            }
        }
    }
    let dilate = |r: i32| {
        let mut out = vec![false; (w * h) as usize];
        for y in 0..h {
            for x in 0..w {
                if !seam[idx(x, y)] {
                    continue;
                }
                for yy in (y - r).max(0)..=(y + r).min(h - 1) {
                    for xx in (x - r).max(0)..=(x + r).min(w - 1) {
                        out[idx(xx, yy)] = true;
                    }
                }
            }
        }
        out
    };
    let near = dilate(band);
    let far = dilate(away);
    let away_mask = (0..(w * h) as usize).map(|i| f.pixels[i].valid && !far[i]).collect();
    let near_mask = (0..(w * h) as usize).map(|i| f.pixels[i].valid && near[i]).collect();
    (near_mask, away_mask)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bump_filtered_moments_match_brute_force_averages() {
        // The closed form against a 400 x 400 average of the slopes over the footprint, for
        // footprints from a tenth of a period to several periods, skewed and rotated.
        let b = Bump::SPHERE;
        for (uv, dx, dy) in [([0.313f32, 0.62f32], [6e-4f32, 1e-4f32], [-2e-4f32, 9e-4f32]), ([0.1, 0.9], [4e-3, 0.0], [0.0, 3e-3]), ([0.77, 0.05], [2e-2, 5e-3], [-1e-2, 3e-2]), ([0.5, 0.5], [1e-5, 0.0], [0.0, 1e-5])] {
            let n = 400;
            let (mut m, mut s2) = ([0f64; 2], [0f64; 3]);
            for i in 0..n {
                for j in 0..n {
                    let (a, c) = ((i as f32 + 0.5) / n as f32 - 0.5, (j as f32 + 0.5) / n as f32 - 0.5);
                    let s = b.slope([uv[0] + a * dx[0] + c * dy[0], uv[1] + a * dx[1] + c * dy[1]]).map(f64::from);
                    m[0] += s[0];
                    m[1] += s[1];
                    s2[0] += s[0] * s[0];
                    s2[1] += s[1] * s[1];
                    s2[2] += s[0] * s[1];
                }
            }
            let k = f64::from(n * n);
            let (m, s2) = (m.map(|v| v / k), s2.map(|v| v / k));
            let want = [s2[0] - m[0] * m[0], s2[1] - m[1] * m[1], s2[2] - m[0] * m[1]];
            let (mu, cov) = b.filtered(uv, dx, dy);
            for c in 0..2 {
                assert!((f64::from(mu[c]) - m[c]).abs() < 2e-4, "{uv:?}: mean {mu:?} vs {m:?}");
            }
            for c in 0..3 {
                assert!((f64::from(cov[c]) - want[c]).abs() < 2e-4, "{uv:?} {dx:?} {dy:?}: covariance {cov:?} vs {want:?}");
            }
        }
        // A point footprint has no covariance; one of many periods has A^2 / 2 per axis.
        let (_, c0) = b.filtered([0.3, 0.4], [0.0; 2], [0.0; 2]);
        assert!(c0.iter().all(|v| v.abs() < 1e-7), "{c0:?}");
        let (_, c1) = b.filtered([0.3, 0.4], [0.5, 0.0], [0.0, 0.5]);
        let half = 0.5 * b.amplitude * b.amplitude;
        assert!((c1[0] - half).abs() < 1e-3 * half && (c1[1] - half).abs() < 1e-3 * half && c1[2].abs() < 1e-3 * half, "{c1:?}");
    }
}
