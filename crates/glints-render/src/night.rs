//! The night scene of the thesis's scenario 3, built procedurally in one place so the benchmark
//! (`glints bench --scenario 3`) and the viewer render the same thing.
//!
//! Contents (SPEC §4): a snowy ground plane, 35 glinty objects (the ground, 14 gifts = cubes,
//! 8 snowmen = two stacked spheres each, 11 fences = scaled cubes, 1 ornament = the torus knot),
//! 135 lights without shadows (109 spot lights on lamp posts, 25 short-range point lights, one
//! weak directional moon), about 200 k triangles (16 spheres x 9216 + the knot's 49152 + boxes),
//! and 240 snow flakes (tiny non-glinty cubes, static: the renderer uploads transforms once).
//! Every material that carries the method is glinty, so `--method` / the benchmark's method
//! switch applies to all of them; lamp posts and flakes are plain (`none`, not glinty).
//!
//! [`night_camera`] is a 31 s loop (t and t + 31 give the same camera).

use crate::mesh::MeshKind;
use crate::scene::{Light, LightKind, Material, Object, OrbitCamera, Scene};
use glam::{Mat4, Quat, Vec3};
use glints_methods::{BaseMaterial, MethodInfo};

/// Length of the camera loop in seconds.
pub const NIGHT_LOOP_SECONDS: f32 = 31.0;
/// Spot lights on lamp posts, point lights, and the directional moon.
pub const NIGHT_SPOT_LIGHTS: usize = 109;
pub const NIGHT_POINT_LIGHTS: usize = 25;
/// Objects whose material is glinty (carry the method).
pub const NIGHT_GLINTY_OBJECTS: usize = 35;

/// The snow flakes' material (not glinty): [`remove_snow`] finds the flakes by it.
pub const NIGHT_SNOW_MATERIAL: &str = "snow flake";

/// Small deterministic hash in [0, 1) (no RNG crate, the same scene on every machine).
fn hash01(i: u32, salt: u32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ salt.wrapping_mul(0x85EB_CA6B);
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

fn material(name: &str, method: &'static MethodInfo, color: [f32; 3], metallic: f32, alpha: f32, seed: u32, glinty: bool) -> Material {
    let base = BaseMaterial { base_color: color, metallic, alpha: [alpha, alpha], seed, ..BaseMaterial::default() };
    // "default" always exists (the documented defaults); a failure here is a registry bug.
    let params = method.preset("default").unwrap_or_else(|_| method.defaults());
    Material { name: name.into(), base, method, preset: "default".into(), params, glinty, glints_on: true, textures: None, uv_less: false }
}

fn object(mesh: MeshKind, material: usize, pos: Vec3, yaw_deg: f32, scale: Vec3) -> Object {
    Object { mesh, transform: Mat4::from_scale_rotation_translation(scale, Quat::from_rotation_y(yaw_deg.to_radians()), pos), material }
}

/// The night scene with `method` on every glinty material.
pub fn night_scene(method: &'static MethodInfo) -> Scene {
    let plain = glints_methods::baseline();
    // Materials: glinty ones first (index = what objects refer to).
    let mut materials = vec![
        material("snow ground", method, [0.85, 0.88, 0.95], 0.0, 0.25, 101, true),
        material("gift red", method, [0.55, 0.05, 0.05], 0.3, 0.2, 102, true),
        material("gift green", method, [0.05, 0.4, 0.1], 0.3, 0.2, 103, true),
        material("gift gold", method, [0.9, 0.7, 0.3], 1.0, 0.18, 104, true),
        material("gift blue", method, [0.1, 0.15, 0.6], 0.3, 0.22, 105, true),
        material("snowman", method, [0.9, 0.92, 0.96], 0.0, 0.3, 106, true),
        material("fence", method, [0.35, 0.22, 0.12], 0.0, 0.35, 107, true),
        material("ornament", method, [0.8, 0.8, 0.85], 1.0, 0.15, 108, true),
    ];
    let lamp = materials.len();
    materials.push(material("lamp post", plain, [0.05, 0.05, 0.05], 1.0, 0.4, 109, false));
    let flake = materials.len();
    materials.push(material(NIGHT_SNOW_MATERIAL, plain, [0.9, 0.9, 1.0], 0.0, 0.5, 110, false));

    let mut objects = Vec::new();
    // 1 ground: 60 m x 60 m.
    objects.push(object(MeshKind::Plane, 0, Vec3::ZERO, 0.0, Vec3::new(30.0, 1.0, 30.0)));
    // 14 gifts on a ring around the centre.
    for i in 0..14u32 {
        let a = i as f32 / 14.0 * std::f32::consts::TAU;
        let r = 4.0 + 2.5 * hash01(i, 1);
        let s = 0.25 + 0.25 * hash01(i, 2);
        let pos = Vec3::new(r * a.cos(), s, r * a.sin());
        objects.push(object(MeshKind::Cube, 1 + (i as usize % 4), pos, 90.0 * hash01(i, 3), Vec3::splat(s)));
    }
    // 8 snowmen: a body and a head (two spheres, one glinty object each counted as one snowman).
    for i in 0..8u32 {
        let a = (i as f32 + 0.5) / 8.0 * std::f32::consts::TAU;
        let r = 9.0 + 2.0 * hash01(i, 4);
        let (x, z) = (r * a.cos(), r * a.sin());
        objects.push(object(MeshKind::Sphere, 5, Vec3::new(x, 0.6, z), 0.0, Vec3::splat(0.6)));
        objects.push(object(MeshKind::Sphere, 5, Vec3::new(x, 1.45, z), 0.0, Vec3::splat(0.38)));
    }
    // 11 fence segments (scaled cubes) on an outer arc.
    for i in 0..11u32 {
        let a = (i as f32 / 11.0) * std::f32::consts::PI + 0.3;
        let r = 14.0;
        let pos = Vec3::new(r * a.cos(), 0.5, r * a.sin());
        objects.push(object(MeshKind::Cube, 6, pos, -a.to_degrees() + 90.0, Vec3::new(1.9, 0.5, 0.06)));
    }
    // 1 ornament: the torus knot in the middle.
    objects.push(object(MeshKind::Model, 7, Vec3::new(0.0, 1.6, 0.0), 0.0, Vec3::splat(1.2)));

    // 109 lamp posts (thin boxes) with a spot light each: an 11 x 10 grid, 4 m apart, minus one.
    let mut lights = Vec::new();
    let mut n = 0;
    'posts: for gz in 0..10 {
        for gx in 0..11 {
            if n == NIGHT_SPOT_LIGHTS {
                break 'posts;
            }
            let (x, z) = (-20.0 + 4.0 * gx as f32 + 0.7, -18.0 + 4.0 * gz as f32 + 0.7);
            objects.push(object(MeshKind::Cube, lamp, Vec3::new(x, 1.5, z), 0.0, Vec3::new(0.05, 1.5, 0.05)));
            let warm = 0.8 + 0.2 * hash01(n as u32, 5);
            lights.push(Light {
                kind: LightKind::Spot { position: Vec3::new(x, 3.1, z), direction: Vec3::NEG_Y, range: 8.0, inner_deg: 25.0, outer_deg: 50.0 },
                color: Vec3::new(1.0, warm, 0.6 * warm),
                intensity: 40.0,
            });
            n += 1;
        }
    }
    // 25 point lights (fairy lights), short range, on a 5 x 5 grid at knee height.
    for i in 0..NIGHT_POINT_LIGHTS as u32 {
        let (gx, gz) = ((i % 5) as f32, (i / 5) as f32);
        let p = Vec3::new(-10.0 + 5.0 * gx + hash01(i, 6), 0.8 + 0.6 * hash01(i, 7), -10.0 + 5.0 * gz + hash01(i, 8));
        let c = [Vec3::new(1.0, 0.3, 0.2), Vec3::new(0.3, 1.0, 0.4), Vec3::new(0.4, 0.5, 1.0), Vec3::new(1.0, 0.9, 0.4)][i as usize % 4];
        lights.push(Light { kind: LightKind::Point { position: p, range: 4.0 }, color: c, intensity: 6.0 });
    }
    // The moon: weak, cold, from high up.
    lights.push(Light { kind: LightKind::Directional { direction: Vec3::new(0.3, -1.0, 0.4).normalize() }, color: Vec3::new(0.6, 0.7, 1.0), intensity: 0.05 });

    // 240 snow flakes: tiny cubes scattered in the air (static).
    for i in 0..240u32 {
        let p = Vec3::new(-15.0 + 30.0 * hash01(i, 9), 0.3 + 6.0 * hash01(i, 10), -15.0 + 30.0 * hash01(i, 11));
        objects.push(object(MeshKind::Cube, flake, p, 45.0 * hash01(i, 12), Vec3::splat(0.02)));
    }

    let mut s = empty_scene("night");
    (s.camera, s.materials, s.objects, s.lights, s.background) = (night_camera(0.0), materials, objects, lights, Vec3::new(0.004, 0.005, 0.012));
    s
}

/// Removes the snow flakes (the viewer's particle toggle); the materials, lights and every other
/// object stay, so the scene with and without snow differs only by the flakes.
pub fn remove_snow(s: &mut Scene) {
    if let Some(i) = s.materials.iter().position(|m| m.name == NIGHT_SNOW_MATERIAL) {
        s.objects.retain(|o| o.material != i);
    }
}

/// A scene whose fields are then replaced (built through the scene format, so fields added to
/// `Scene` later get their defaults here too).
fn empty_scene(name: &str) -> Scene {
    Scene::from_toml("[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n", name).expect("the minimal scene parses")
}

/// The camera at time `t_seconds` of the 31 s loop: one turn around the scene while the
/// distance and height breathe (both periodic in the loop, so the path closes).
pub fn night_camera(t_seconds: f32) -> OrbitCamera {
    let u = (t_seconds / NIGHT_LOOP_SECONDS).rem_euclid(1.0) * std::f32::consts::TAU;
    OrbitCamera {
        yaw_deg: u.to_degrees(),
        pitch_deg: 18.0 + 8.0 * (2.0 * u).sin(),
        distance: 16.0 + 5.0 * u.cos(),
        target: Vec3::new(2.0 * u.sin(), 1.0, 2.0 * (2.0 * u).cos()),
        fov_y_deg: 50.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn night_scene_counts() {
        let m = glints_methods::method("none").unwrap();
        let s = night_scene(m);
        assert_eq!(s.lights.len(), 135);
        let glinty = s.objects.iter().filter(|o| s.materials[o.material].glinty).count();
        // 8 snowmen are 16 sphere objects: 35 glinty things = 43 glinty draw objects.
        assert_eq!(glinty, NIGHT_GLINTY_OBJECTS + 8);
        let tris: usize = s.objects.iter().map(|o| o.mesh.build().indices.len() / 3).sum();
        assert!((180_000..230_000).contains(&tris), "{tris} triangles");
        assert_eq!(night_camera(0.0), night_camera(NIGHT_LOOP_SECONDS));
    }

    #[test]
    fn remove_snow_drops_only_the_flakes() {
        // Would catch removing nothing (a renamed material) or removing glinty objects too.
        let m = glints_methods::method("none").unwrap();
        let mut s = night_scene(m);
        let before = s.objects.len();
        remove_snow(&mut s);
        assert_eq!(before - s.objects.len(), 240);
        let glinty = s.objects.iter().filter(|o| s.materials[o.material].glinty).count();
        assert_eq!(glinty, NIGHT_GLINTY_OBJECTS + 8);
        assert_eq!(s.lights.len(), 135);
    }
}
