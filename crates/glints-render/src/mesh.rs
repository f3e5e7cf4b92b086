//! Procedural meshes, all with UVs and tangents: plane, cube, UV sphere, capsule and a torus
//! knot (the test model: its UVs have seams where the tube closes and where the knot closes).

use glam::{Vec2, Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// One vertex: object-space position and normal, UV, tangent (xyz = direction of +u,
/// w = handedness so that bitangent = w * cross(n, t) points along +v).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    pub tangent: [f32; 4],
}

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshKind {
    /// 2 x 2 square in the xz plane, facing +y; UV (0,0)..(1,1).
    Plane,
    /// Cube of side 2; each face has the whole UV square.
    Cube,
    /// UV sphere of radius 1; u around the y axis, v from pole to pole.
    Sphere,
    /// Capsule of radius 0.5 and total height 2 along y.
    Capsule,
    /// (2,3) torus knot, tube radius 0.18, about 1.1 in radius: the test model with UV seams.
    Model,
    /// Mesh number N of the scene's imported meshes (`Scene::meshes`, from glTF files).
    #[serde(skip)]
    Imported(u32),
}

impl MeshKind {
    pub const ALL: [MeshKind; 5] = [Self::Plane, Self::Cube, Self::Sphere, Self::Capsule, Self::Model];

    pub fn name(self) -> &'static str {
        match self {
            Self::Plane => "plane",
            Self::Cube => "cube",
            Self::Sphere => "sphere",
            Self::Capsule => "capsule",
            Self::Model => "model",
            Self::Imported(_) => "imported",
        }
    }

    pub fn build(self) -> Mesh {
        match self {
            Self::Plane => plane(),
            Self::Cube => cube(),
            Self::Sphere => uv_sphere(96, 48),
            Self::Capsule => capsule(96, 16, 8),
            Self::Model => torus_knot(512, 48),
            // Imported meshes live in the scene (Scene::mesh_data); alone, they are empty.
            Self::Imported(_) => Mesh::default(),
        }
    }
}

fn vertex(p: Vec3, n: Vec3, uv: Vec2, t: Vec3, w: f32) -> Vertex {
    Vertex { position: p.into(), normal: n.into(), uv: uv.into(), tangent: Vec4::new(t.x, t.y, t.z, w).into() }
}

pub fn plane() -> Mesh {
    let n = Vec3::Y;
    let t = Vec3::X;
    // u along +x, v along +z; bitangent = w cross(n, t) = w * (-z), so w = -1 gives +z.
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let vertices = corners
        .iter()
        .map(|&(x, z)| vertex(Vec3::new(x, 0.0, z), n, Vec2::new((x + 1.0) / 2.0, (z + 1.0) / 2.0), t, -1.0))
        .collect();
    // Counter-clockwise seen from +y.
    Mesh { vertices, indices: vec![0, 2, 1, 0, 3, 2] }
}

pub fn cube() -> Mesh {
    let mut m = Mesh::default();
    // Each face: normal n, tangent t (+u), bitangent b (+v), with b = cross(n, t).
    for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
        let t = if n.y.abs() > 0.5 { Vec3::X } else { Vec3::Y.cross(n) };
        let b = n.cross(t);
        let base = m.vertices.len() as u32;
        for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            let p = n + t * (2.0 * u - 1.0) + b * (2.0 * v - 1.0);
            m.vertices.push(vertex(p, n, Vec2::new(u, v), t, 1.0));
        }
        // t x b = n, so (0,1,2) is counter-clockwise seen from outside.
        m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// A parametric surface over (u, v) in [0,1]^2: `f` gives position and normal; the tangent is
/// dP/du (numerically), made orthogonal to the normal. (nu+1) x (nv+1) vertices: the seam
/// vertices are duplicated so UVs jump from 1 back to 0 there.
fn parametric(nu: u32, nv: u32, uv_scale: Vec2, f: impl Fn(f32, f32) -> (Vec3, Vec3)) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=nv {
        let v = j as f32 / nv as f32;
        for i in 0..=nu {
            let u = i as f32 / nu as f32;
            let (p, n) = f(u, v);
            let e = 1e-3;
            let du = |v: f32| {
                let (pa, _) = f((u - e).max(0.0), v);
                let (pb, _) = f((u + e).min(1.0), v);
                let t = pb - pa;
                t - n * n.dot(t)
            };
            let mut t = du(v);
            if t.length_squared() < 1e-12 {
                // Degenerate (a pole, where dP/du = 0): the limit of dP/du from inside.
                t = du(v.clamp(1e-2, 1.0 - 1e-2));
            }
            if t.length_squared() < 1e-12 {
                t = n.any_orthonormal_vector();
            }
            let t = t.normalize();
            // Handedness: bitangent must follow +v.
            let (pc, _) = f(u, (v - e).max(0.0));
            let (pd, _) = f(u, (v + e).min(1.0));
            let w = if n.cross(t).dot(pd - pc) >= 0.0 { 1.0 } else { -1.0 };
            m.vertices.push(vertex(p, n, Vec2::new(u, v) * uv_scale, t, w));
        }
    }
    let row = nu + 1;
    for j in 0..nv {
        for i in 0..nu {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row + 1, a + row);
            m.indices.extend([a, b, c, a, c, d]);
        }
    }
    fix_winding(&mut m);
    m
}

/// Makes every triangle counter-clockwise seen from the side its vertex normals point to.
fn fix_winding(m: &mut Mesh) {
    for tri in m.indices.chunks_mut(3) {
        let p = |k: usize| Vec3::from(m.vertices[tri[k] as usize].position);
        let n = Vec3::from(m.vertices[tri[0] as usize].normal)
            + Vec3::from(m.vertices[tri[1] as usize].normal)
            + Vec3::from(m.vertices[tri[2] as usize].normal);
        if (p(1) - p(0)).cross(p(2) - p(0)).dot(n) < 0.0 {
            tri.swap(1, 2);
        }
    }
}

pub fn uv_sphere(nu: u32, nv: u32) -> Mesh {
    parametric(nu, nv, Vec2::ONE, |u, v| {
        let phi = u * std::f32::consts::TAU;
        let theta = v * std::f32::consts::PI;
        let n = Vec3::new(theta.sin() * phi.cos(), -theta.cos(), -theta.sin() * phi.sin());
        (n, n)
    })
}

pub fn capsule(nu: u32, n_cap: u32, n_side: u32) -> Mesh {
    // Profile: bottom hemisphere, cylinder of height 1, top hemisphere; v is arc length
    // along the profile (so UV texel size is uniform along it).
    let r = 0.5f32;
    let half = 0.5f32;
    let cap_len = std::f32::consts::FRAC_PI_2 * r;
    let total = 2.0 * cap_len + 2.0 * half;
    let nv = 2 * n_cap + n_side;
    parametric(nu, nv, Vec2::new(1.0, 1.0), move |u, v| {
        let phi = u * std::f32::consts::TAU;
        let s = v * total;
        let (y, rad, ny) = if s < cap_len {
            let a = -std::f32::consts::FRAC_PI_2 + s / r; // -pi/2 .. 0
            (-half + r * a.sin(), r * a.cos(), a.sin())
        } else if s < cap_len + 2.0 * half {
            (-half + (s - cap_len), r, 0.0)
        } else {
            let a = (s - cap_len - 2.0 * half) / r; // 0 .. pi/2
            (half + r * a.sin(), r * a.cos(), a.sin())
        };
        let nr = (1.0 - ny * ny).max(0.0).sqrt();
        let dir = Vec3::new(phi.cos(), 0.0, -phi.sin());
        let p = dir * rad + Vec3::Y * y;
        let n = (dir * nr + Vec3::Y * ny).normalize();
        (p, n)
    })
}

pub fn torus_knot(n_along: u32, n_around: u32) -> Mesh {
    // (p, q) = (2, 3) torus knot; frame as in common tube generators: T = C'(s), N from the
    // position sum, B = T x N. UV: u around the knot (x 8 so texels stay square), v around the tube.
    let (p, q) = (2.0f32, 3.0f32);
    let tube = 0.18f32;
    let curve = move |s: f32| {
        let a = s * std::f32::consts::TAU * p;
        let cq = (q / p * a).cos();
        Vec3::new((2.0 + cq) * 0.5 * a.cos(), (q / p * a).sin() * 0.5, (2.0 + cq) * 0.5 * a.sin()) * 0.75
    };
    parametric(n_along, n_around, Vec2::new(8.0, 1.0), move |u, v| {
        let c0 = curve(u);
        let c1 = curve(u + 1e-3);
        let t = (c1 - c0).normalize();
        let mut nrm = c1 + c0;
        let b = t.cross(nrm).normalize();
        nrm = b.cross(t).normalize();
        let a = v * std::f32::consts::TAU;
        let n = (nrm * a.cos() + b * a.sin()).normalize();
        (c0 + n * tube, n)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_are_valid() {
        for k in MeshKind::ALL {
            let m = k.build();
            assert!(m.indices.len() % 3 == 0 && !m.indices.is_empty(), "{k:?}");
            for v in &m.vertices {
                let n = Vec3::from(v.normal);
                let t = Vec3::from_slice(&v.tangent[..3]);
                assert!((n.length() - 1.0).abs() < 1e-3, "{k:?} normal {n}");
                assert!((t.length() - 1.0).abs() < 1e-3, "{k:?} tangent {t}");
                assert!(n.dot(t).abs() < 1e-3, "{k:?} tangent not orthogonal");
                assert!(v.tangent[3].abs() == 1.0);
                assert!(v.uv.iter().all(|x| x.is_finite()));
            }
            for &i in &m.indices {
                assert!((i as usize) < m.vertices.len());
            }
        }
    }

    #[test]
    fn tangent_follows_u_and_bitangent_follows_v() {
        // On every triangle, the interpolated tangent frame must agree with the UV gradient:
        // dP/du has positive dot with t, dP/dv with w * cross(n, t).
        for k in MeshKind::ALL {
            let m = k.build();
            let mut bad = 0;
            for tri in m.indices.chunks(3) {
                let v: Vec<_> = tri.iter().map(|&i| m.vertices[i as usize]).collect();
                let p = |i: usize| Vec3::from(v[i].position);
                let uv = |i: usize| Vec2::from(v[i].uv);
                let (e1, e2) = (p(1) - p(0), p(2) - p(0));
                let (d1, d2) = (uv(1) - uv(0), uv(2) - uv(0));
                let det = d1.x * d2.y - d1.y * d2.x;
                if det.abs() < 1e-12 || e1.cross(e2).length_squared() < 1e-14 || d1.x.abs() > 0.5 || d2.x.abs() > 0.5 {
                    continue; // degenerate in UV or in space (the sphere's poles), or straddling a seam
                }
                let dpdu = (e1 * d2.y - e2 * d1.y) / det;
                let dpdv = (e2 * d1.x - e1 * d2.x) / det;
                let n = Vec3::from(v[0].normal);
                let t = Vec3::from_slice(&v[0].tangent[..3]);
                let b = n.cross(t) * v[0].tangent[3];
                if dpdu.dot(t) <= 0.0 || dpdv.dot(b) <= 0.0 {
                    bad += 1;
                }
            }
            assert_eq!(bad, 0, "{k:?}: {bad} triangles with a tangent frame against the UVs");
        }
    }

    #[test]
    fn model_has_uv_seams() {
        // The test model must have vertices at the same position with different UVs.
        let m = MeshKind::Model.build();
        let mut seams = 0;
        let mut seen = std::collections::HashMap::new();
        for v in &m.vertices {
            let key = v.position.map(|x| (x * 1e4).round() as i64);
            if let Some(uv) = seen.insert(key, v.uv)
                && uv != v.uv
            {
                seams += 1;
            }
        }
        assert!(seams > 40, "only {seams} seam vertices");
    }
}
