//! Light editing (the viewer's Lights panel): a scene's lights with an on/off flag each, and
//! the edits the panel makes, applied without a window so they can be tested. Every edit keeps
//! the light valid for the renderer: numbers are clamped to the ranges below (the same ranges
//! the scene file accepts, with upper bounds so a drag cannot run away), and an edit that has no
//! meaning (a non-finite number, a zero direction, an index past the list) is refused with a
//! message and changes nothing, so no NaN ever reaches the light buffer.

use glam::Vec3;
use glints_render::scene::{Light, LightKind};

/// Intensity range: W/sr for point and spot lights, W/m² for directional ones, W (the emitted
/// power) for the area lights rect, disk and sphere.
pub const INTENSITY_MAX: f32 = 1.0e6;
/// Range of a point or spot light, metres: beyond it the light contributes exactly 0.
pub const RANGE_MIN: f32 = 0.01;
pub const RANGE_MAX: f32 = 1.0e4;
/// Positions stay within this many metres of the origin on each axis (the glTF loader's bound
/// on world positions is 1e7 m; a light is not useful beyond the scene's size anyway).
pub const POSITION_MAX: f32 = 1.0e6;
/// Spot cone half-angles, degrees: 0 <= inner <= outer, outer in [OUTER_MIN, OUTER_MAX]
/// (the scene file wants outer < 90).
pub const OUTER_MIN_DEG: f32 = 0.1;
pub const OUTER_MAX_DEG: f32 = 89.0;
/// Colour: linear RGB, each channel in [0, 1] (the colour picker's range; the brightness is
/// the intensity).
pub const COLOR_MAX: f32 = 1.0;
/// Area light sizes (rect width and height, disk and sphere radius), metres. The scene file
/// accepts [1e-6, 1e4]; edits stop at 0.1 mm, where a light is a point light for any view.
pub const SIZE_MIN: f32 = 1.0e-4;
pub const SIZE_MAX: f32 = 1.0e4;
/// At most this many lights: the per-tile light lists grow with the count (at 4K, 256 lights
/// take 32 400 tiles × 257 × 4 B = 33 MB).
pub const MAX_LIGHTS: usize = 256;

/// The light types the panel can add.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewLight {
    Point,
    Spot,
    Directional,
    Rect,
    Disk,
    Sphere,
}

impl NewLight {
    pub const ALL: [NewLight; 6] = [NewLight::Point, NewLight::Spot, NewLight::Directional, NewLight::Rect, NewLight::Disk, NewLight::Sphere];
    pub fn name(self) -> &'static str {
        match self {
            NewLight::Point => "point",
            NewLight::Spot => "spot",
            NewLight::Directional => "directional",
            NewLight::Rect => "rect",
            NewLight::Disk => "disk",
            NewLight::Sphere => "sphere",
        }
    }
}

/// One edit of the Lights panel. Indices are positions in [`LightList::lights`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightEdit {
    /// A new light of this type, placed for a scene whose objects lie in the sphere
    /// (`centre`, `radius`): above and beside it, about 3 W/m² at the centre.
    Add { kind: NewLight, centre: Vec3, radius: f32 },
    Remove(usize),
    SetOn(usize, bool),
    /// Every light but directional ones: metres (an area light's centre).
    Position(usize, Vec3),
    /// Spot and directional lights: where the light travels; rect and disk lights: the side
    /// that emits (normalized here; a rect's `up` is kept perpendicular to it).
    Direction(usize, Vec3),
    /// Rect lights: the height edge's direction (made perpendicular to the light's direction).
    Up(usize, Vec3),
    /// Every light but directional ones: metres (area lights: from the emitter's nearest point).
    Range(usize, f32),
    /// Area lights, metres: rect width and height; disk and sphere radius (the second ignored).
    Size(usize, f32, f32),
    /// Spot lights: inner and outer cone half-angles, degrees.
    Cone(usize, f32, f32),
    Color(usize, Vec3),
    /// W/sr (point, spot), W/m² (directional) or W (rect, disk, sphere: the emitted power).
    Intensity(usize, f32),
}

/// A light in the editor: the renderer's light and whether it is switched on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EditLight {
    pub light: Light,
    pub on: bool,
}

/// The lights of the scene the viewer shows, in scene order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightList {
    pub lights: Vec<EditLight>,
}

/// The unit of a light's intensity, as the panel shows it.
pub fn intensity_unit(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Directional { .. } => "W/m²",
        k if k.is_area() => "W",
        _ => "W/sr",
    }
}

/// The type's name, as the panel and the scene file write it.
pub fn kind_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
        LightKind::Directional { .. } => "directional",
        LightKind::Rect { .. } => "rect",
        LightKind::Disk { .. } => "disk",
        LightKind::Sphere { .. } => "sphere",
    }
}

/// `up` made perpendicular to `direction` (both unit); None where they are (nearly) parallel.
fn perpendicular(up: Vec3, direction: Vec3) -> Option<Vec3> {
    let p = up - direction * direction.dot(up);
    (p.length() >= 1e-3).then(|| p.normalize())
}

/// A rect's `up` after its direction changed: the old one made perpendicular, or (turned onto
/// the new direction) world +y, or -z for a light facing straight up or down.
fn keep_up(up: Vec3, direction: Vec3) -> Vec3 {
    perpendicular(up, direction)
        .or_else(|| perpendicular(if direction.y.abs() > 0.99 { Vec3::NEG_Z } else { Vec3::Y }, direction))
        .unwrap_or(Vec3::X)
}

fn finite(v: Vec3, what: &str) -> Result<Vec3, String> {
    if v.is_finite() { Ok(v) } else { Err(format!("{what} {v}: every component must be a finite number")) }
}

fn finite_f(x: f32, what: &str) -> Result<f32, String> {
    if x.is_finite() { Ok(x) } else { Err(format!("{what} {x}: must be a finite number")) }
}

/// A unit direction from a finite non-zero vector.
fn direction(v: Vec3) -> Result<Vec3, String> {
    let v = finite(v, "direction")?;
    if v.length() < 1e-6 {
        return Err("direction (0, 0, 0): give a non-zero vector (where the light travels)".into());
    }
    Ok(v.normalize())
}

/// A light's direction as azimuth (degrees about +y, 0 = towards -z) and elevation (degrees
/// above the horizon; negative = downwards), the panel's drag values.
pub fn to_angles(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::NEG_Y);
    let el = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let az = if d.x.abs() < 1e-7 && d.z.abs() < 1e-7 { 0.0 } else { d.x.atan2(-d.z).to_degrees() };
    (az, el)
}

/// The inverse of [`to_angles`].
pub fn from_angles(az_deg: f32, el_deg: f32) -> Vec3 {
    let (a, e) = (az_deg.to_radians(), el_deg.clamp(-90.0, 90.0).to_radians());
    Vec3::new(e.cos() * a.sin(), e.sin(), -e.cos() * a.cos())
}

/// A rect light's turn about its normal, degrees: the angle from the default `up` (world +y
/// made perpendicular to `direction`, or -z for a light facing straight up or down) to `up`,
/// the panel's "turn" drag value.
pub fn rect_turn(direction: Vec3, up: Vec3) -> f32 {
    let e0 = keep_up(Vec3::Y, direction);
    let e1 = direction.cross(e0);
    up.dot(e1).atan2(up.dot(e0)).to_degrees()
}

/// The `up` of a rect light turned `deg` degrees about its normal from the default (the
/// inverse of [`rect_turn`]).
pub fn rect_up_turned(direction: Vec3, deg: f32) -> Vec3 {
    let e0 = keep_up(Vec3::Y, direction);
    let e1 = direction.cross(e0);
    let (s, c) = deg.to_radians().sin_cos();
    (c * e0 + s * e1).normalize()
}

impl LightList {
    pub fn new(lights: &[Light]) -> Self {
        Self { lights: lights.iter().map(|&light| EditLight { light, on: true }).collect() }
    }

    /// The lights that are on, in order: what the renderer draws.
    pub fn lit(&self) -> Vec<Light> {
        self.lights.iter().filter(|l| l.on).map(|l| l.light).collect()
    }

    /// The lights that are off (the scene file gets them as comments).
    pub fn off(&self) -> Vec<Light> {
        self.lights.iter().filter(|l| !l.on).map(|l| l.light).collect()
    }

    /// Applies one edit; Err (and nothing changed) where the edit has no meaning. Numbers are
    /// clamped to the documented ranges.
    pub fn apply(&mut self, e: LightEdit) -> Result<(), String> {
        let count = self.lights.len();
        let at = |i: usize| -> Result<usize, String> {
            if i < count { Ok(i) } else { Err(format!("light {}: there are only {count} lights", i + 1)) }
        };
        match e {
            LightEdit::Add { kind, centre, radius } => {
                if count >= MAX_LIGHTS {
                    return Err(format!("at most {MAX_LIGHTS} lights (the per-tile light lists grow with the count); remove one first"));
                }
                let centre = finite(centre, "scene centre")?.clamp(Vec3::splat(-POSITION_MAX), Vec3::splat(POSITION_MAX));
                let r = finite_f(radius, "scene radius")?.clamp(0.05, 1.0e4);
                // Up and to one side of the scene, at 2.5 radii: d² = (2r)² + (1.5r)².
                let pos = centre + Vec3::new(1.5 * r, 2.0 * r, 0.0);
                let d = (pos - centre).length();
                let towards = (centre - pos).normalize();
                let range = (10.0 * d).clamp(RANGE_MIN, RANGE_MAX);
                let size = |x: f32| x.clamp(SIZE_MIN, SIZE_MAX);
                let kind = match kind {
                    NewLight::Point => LightKind::Point { position: pos, range },
                    NewLight::Spot => LightKind::Spot { position: pos, direction: towards, range, inner_deg: 20.0, outer_deg: 30.0 },
                    NewLight::Directional => LightKind::Directional { direction: Vec3::new(-0.3, -1.0, -0.2).normalize() },
                    NewLight::Rect => LightKind::Rect { position: pos, direction: towards, up: keep_up(Vec3::Y, towards), width: size(r), height: size(0.5 * r), range },
                    NewLight::Disk => LightKind::Disk { position: pos, direction: towards, radius: size(0.3 * r), range },
                    NewLight::Sphere => LightKind::Sphere { position: pos, radius: size(0.2 * r), range },
                };
                // About 3 W/m² at the centre, like the built-in scenes: I = E d² for point and
                // spot; an area light's power for that intensity towards the centre
                // (docs/scene-format.md): P = π I one-sided facing it (rect, disk), 4π I (sphere).
                let i = 3.0 * d * d;
                let intensity = match kind {
                    LightKind::Directional { .. } => 3.0,
                    LightKind::Rect { .. } | LightKind::Disk { .. } => std::f32::consts::PI * i,
                    LightKind::Sphere { .. } => 4.0 * std::f32::consts::PI * i,
                    _ => i,
                }
                .min(INTENSITY_MAX);
                self.lights.push(EditLight { light: Light { kind, color: Vec3::ONE, intensity }, on: true });
            }
            LightEdit::Remove(i) => {
                self.lights.remove(at(i)?);
            }
            LightEdit::SetOn(i, on) => self.lights[at(i)?].on = on,
            LightEdit::Position(i, p) => {
                let p = finite(p, "position")?.clamp(Vec3::splat(-POSITION_MAX), Vec3::splat(POSITION_MAX));
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Point { position, .. }
                    | LightKind::Spot { position, .. }
                    | LightKind::Rect { position, .. }
                    | LightKind::Disk { position, .. }
                    | LightKind::Sphere { position, .. } => *position = p,
                    LightKind::Directional { .. } => return Err(format!("light {}: a directional light has no position (it is at infinity); edit its direction", i + 1)),
                }
            }
            LightEdit::Direction(i, d) => {
                let d = direction(d)?;
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Spot { direction, .. } | LightKind::Directional { direction } | LightKind::Disk { direction, .. } => *direction = d,
                    LightKind::Rect { direction, up, .. } => {
                        *up = keep_up(*up, d);
                        *direction = d;
                    }
                    LightKind::Point { .. } | LightKind::Sphere { .. } => return Err(format!("light {}: a point or sphere light shines every way; it has no direction", i + 1)),
                }
            }
            LightEdit::Up(i, u) => {
                let u = finite(u, "up")?;
                let n = i + 1;
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Rect { direction, up, .. } => {
                        *up = perpendicular(u.normalize_or_zero(), *direction).ok_or_else(|| format!("light {n}: up {u} is parallel to the light's direction; give one across it"))?
                    }
                    _ => return Err(format!("light {n}: only a rect light has an up direction")),
                }
            }
            LightEdit::Size(i, a, b) => {
                let a = finite_f(a, "size")?.clamp(SIZE_MIN, SIZE_MAX);
                let b = finite_f(b, "height")?.clamp(SIZE_MIN, SIZE_MAX);
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Rect { width, height, .. } => (*width, *height) = (a, b),
                    LightKind::Disk { radius, .. } | LightKind::Sphere { radius, .. } => *radius = a,
                    _ => return Err(format!("light {}: only area lights (rect, disk, sphere) have a size", i + 1)),
                }
            }
            LightEdit::Range(i, r) => {
                let r = finite_f(r, "range")?.clamp(RANGE_MIN, RANGE_MAX);
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Point { range, .. }
                    | LightKind::Spot { range, .. }
                    | LightKind::Rect { range, .. }
                    | LightKind::Disk { range, .. }
                    | LightKind::Sphere { range, .. } => *range = r,
                    LightKind::Directional { .. } => return Err(format!("light {}: a directional light has no range", i + 1)),
                }
            }
            LightEdit::Cone(i, inner, outer) => {
                let outer = finite_f(outer, "outer angle")?.clamp(OUTER_MIN_DEG, OUTER_MAX_DEG);
                let inner = finite_f(inner, "inner angle")?.clamp(0.0, outer);
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Spot { inner_deg, outer_deg, .. } => (*inner_deg, *outer_deg) = (inner, outer),
                    _ => return Err(format!("light {}: only a spot light has a cone", i + 1)),
                }
            }
            LightEdit::Color(i, c) => {
                let c = finite(c, "colour")?.clamp(Vec3::ZERO, Vec3::splat(COLOR_MAX));
                self.lights[at(i)?].light.color = c;
            }
            LightEdit::Intensity(i, x) => {
                let x = finite_f(x, "intensity")?.clamp(0.0, INTENSITY_MAX);
                self.lights[at(i)?].light.intensity = x;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_finite(l: &Light) -> bool {
        let v = match l.kind {
            LightKind::Point { position, range } => position.is_finite() && range.is_finite() && range > 0.0,
            LightKind::Spot { position, direction, range, inner_deg, outer_deg } => {
                position.is_finite() && (direction.length() - 1.0).abs() < 1e-5 && range > 0.0 && (0.0..=outer_deg).contains(&inner_deg) && outer_deg < 90.0
            }
            LightKind::Directional { direction } => (direction.length() - 1.0).abs() < 1e-5,
            LightKind::Rect { position, direction, up, width, height, range } => {
                position.is_finite() && (direction.length() - 1.0).abs() < 1e-5 && (up.length() - 1.0).abs() < 1e-5 && up.dot(direction).abs() < 1e-5 && (SIZE_MIN..=SIZE_MAX).contains(&width) && (SIZE_MIN..=SIZE_MAX).contains(&height) && range > 0.0
            }
            LightKind::Disk { position, direction, radius, range } => position.is_finite() && (direction.length() - 1.0).abs() < 1e-5 && (SIZE_MIN..=SIZE_MAX).contains(&radius) && range > 0.0,
            LightKind::Sphere { position, radius, range } => position.is_finite() && (SIZE_MIN..=SIZE_MAX).contains(&radius) && range > 0.0,
        };
        v && l.color.is_finite() && l.color.min_element() >= 0.0 && l.intensity.is_finite() && l.intensity >= 0.0
    }

    /// One light of each type that `kinds` names, in order.
    fn of(kinds: &[NewLight]) -> LightList {
        let mut l = LightList::default();
        for &kind in kinds {
            l.apply(LightEdit::Add { kind, centre: Vec3::new(0.0, 0.5, 0.0), radius: 1.0 }).unwrap();
        }
        l
    }

    /// One light of every type: point, spot, directional, rect, disk, sphere.
    fn every() -> LightList {
        of(&NewLight::ALL)
    }

    #[test]
    fn added_lights_are_valid_and_light_the_centre() {
        // Would catch a new light that points away from the scene, sits inside it, or has a
        // zero / runaway intensity.
        let l = every();
        assert_eq!(l.lights.iter().map(|l| kind_name(&l.light.kind)).collect::<Vec<_>>(), ["point", "spot", "directional", "rect", "disk", "sphere"]);
        let c = Vec3::new(0.0, 0.5, 0.0);
        for e in &l.lights {
            assert!(e.on && all_finite(&e.light), "{e:?}");
            match e.light.kind {
                LightKind::Point { position, range } => {
                    let d = (position - c).length();
                    assert!(d > 1.0 && range > d, "{e:?}");
                    let irradiance = e.light.intensity / (d * d);
                    assert!((irradiance - 3.0).abs() < 0.01, "irradiance {irradiance}");
                }
                LightKind::Spot { position, direction, .. } | LightKind::Rect { position, direction, .. } | LightKind::Disk { position, direction, .. } => {
                    assert!(direction.dot((c - position).normalize()) > 0.999, "{e:?} misses the centre")
                }
                LightKind::Directional { direction } => assert!(direction.y < -0.5, "a directional light from below"),
                LightKind::Sphere { position, radius, .. } => {
                    // Power 4π I: the intensity towards the centre is I, as for the point light.
                    let d = (position - c).length();
                    assert!(radius < 0.5 * d);
                    let irradiance = e.light.intensity / (4.0 * std::f32::consts::PI) / (d * d);
                    assert!((irradiance - 3.0).abs() < 0.01, "irradiance {irradiance}");
                }
            }
        }
    }

    #[test]
    fn edits_clamp_to_the_documented_ranges_and_never_make_nan() {
        // Would catch an edit that lets a value out of its range (a negative intensity, a range
        // of 0, inner > outer, outer >= 90) or a NaN / zero vector reaching the light.
        let mut l = every();
        let huge = 1.0e30;
        for i in 0..3 {
            l.apply(LightEdit::Intensity(i, huge)).unwrap();
            assert_eq!(l.lights[i].light.intensity, INTENSITY_MAX);
            l.apply(LightEdit::Intensity(i, -5.0)).unwrap();
            assert_eq!(l.lights[i].light.intensity, 0.0);
            l.apply(LightEdit::Color(i, Vec3::new(-1.0, 0.5, 9.0))).unwrap();
            assert_eq!(l.lights[i].light.color, Vec3::new(0.0, 0.5, 1.0));
        }
        l.apply(LightEdit::Range(0, 0.0)).unwrap();
        l.apply(LightEdit::Position(0, Vec3::new(1e12, -1e12, 3.0))).unwrap();
        assert_eq!(l.lights[0].light.kind, LightKind::Point { position: Vec3::new(POSITION_MAX, -POSITION_MAX, 3.0), range: RANGE_MIN });
        l.apply(LightEdit::Range(1, 1e9)).unwrap();
        l.apply(LightEdit::Cone(1, 80.0, 120.0)).unwrap();
        let LightKind::Spot { range, inner_deg, outer_deg, .. } = l.lights[1].light.kind else { panic!() };
        assert_eq!((range, inner_deg, outer_deg), (RANGE_MAX, 80.0, OUTER_MAX_DEG));
        l.apply(LightEdit::Cone(1, 50.0, 10.0)).unwrap();
        let LightKind::Spot { inner_deg, outer_deg, .. } = l.lights[1].light.kind else { panic!() };
        assert_eq!((inner_deg, outer_deg), (10.0, 10.0), "inner is clamped to outer");
        // Area lights: sizes clamp; a rect keeps up ⟂ direction when turned, even onto its up.
        l.apply(LightEdit::Size(3, 0.0, 1e9)).unwrap();
        let LightKind::Rect { width, height, up, .. } = l.lights[3].light.kind else { panic!() };
        assert_eq!((width, height), (SIZE_MIN, SIZE_MAX));
        l.apply(LightEdit::Direction(3, up)).unwrap();
        l.apply(LightEdit::Size(4, -1.0, 0.0)).unwrap();
        l.apply(LightEdit::Size(5, 2.0, f32::MAX)).unwrap();
        assert!(matches!(l.lights[4].light.kind, LightKind::Disk { radius: SIZE_MIN, .. }));
        assert!(matches!(l.lights[5].light.kind, LightKind::Sphere { radius: 2.0, .. }));
        l.apply(LightEdit::Up(3, Vec3::new(1.0, 0.0, 1.0))).unwrap();
        l.apply(LightEdit::Range(5, -3.0)).unwrap();
        l.apply(LightEdit::Position(5, Vec3::new(0.0, 1e30, 0.0))).unwrap();
        l.apply(LightEdit::Intensity(5, 1e12)).unwrap();
        assert_eq!(l.lights[5].light.kind, LightKind::Sphere { position: Vec3::new(0.0, POSITION_MAX, 0.0), radius: 2.0, range: RANGE_MIN });
        assert!(l.lights[5].light.area_radiance().is_finite());
        l.apply(LightEdit::Direction(2, Vec3::new(0.0, -3.0, 4.0))).unwrap();
        assert_eq!(l.lights[2].light.kind, LightKind::Directional { direction: Vec3::new(0.0, -0.6, 0.8) });
        // Meaningless edits are refused and change nothing.
        let before = l.clone();
        for bad in [
            LightEdit::Intensity(0, f32::NAN),
            LightEdit::Range(0, f32::INFINITY),
            LightEdit::Position(1, Vec3::new(f32::NAN, 0.0, 0.0)),
            LightEdit::Direction(1, Vec3::ZERO),
            LightEdit::Direction(2, Vec3::new(0.0, f32::NEG_INFINITY, 0.0)),
            LightEdit::Cone(1, f32::NAN, 30.0),
            LightEdit::Color(0, Vec3::splat(f32::NAN)),
            LightEdit::Position(2, Vec3::ONE),
            LightEdit::Direction(0, Vec3::Y),
            LightEdit::Range(2, 3.0),
            LightEdit::Cone(0, 10.0, 20.0),
            LightEdit::Size(0, 1.0, 1.0),
            LightEdit::Size(3, f32::NAN, 1.0),
            LightEdit::Up(4, Vec3::Y),
            LightEdit::Direction(5, Vec3::Y),
            LightEdit::Up(3, Vec3::ZERO),
            LightEdit::Remove(6),
            LightEdit::SetOn(7, false),
            LightEdit::Add { kind: NewLight::Point, centre: Vec3::splat(f32::NAN), radius: 1.0 },
        ] {
            let msg = l.apply(bad).expect_err(&format!("{bad:?} accepted"));
            assert!(!msg.is_empty());
            assert_eq!(l, before, "{bad:?} changed the lights");
        }
        assert!(l.lights.iter().all(|e| all_finite(&e.light)));
    }

    #[test]
    fn off_and_removed_lights_leave_the_lit_list() {
        // Would catch a switched-off light still drawn, or a removal that drops the wrong one.
        let mut l = of(&[NewLight::Point, NewLight::Spot, NewLight::Directional]);
        l.apply(LightEdit::SetOn(0, false)).unwrap();
        assert_eq!(l.lit().len(), 2);
        assert_eq!(l.off().len(), 1);
        assert!(matches!(l.lit()[0].kind, LightKind::Spot { .. }));
        l.apply(LightEdit::Remove(1)).unwrap();
        assert_eq!(l.lights.len(), 2);
        assert!(matches!(l.lit()[..], [Light { kind: LightKind::Directional { .. }, .. }]));
        while l.lights.len() < MAX_LIGHTS {
            l.apply(LightEdit::Add { kind: NewLight::Point, centre: Vec3::ZERO, radius: 1.0 }).unwrap();
        }
        assert!(l.apply(LightEdit::Add { kind: NewLight::Point, centre: Vec3::ZERO, radius: 1.0 }).unwrap_err().contains("at most"));
    }

    #[test]
    fn direction_angles_round_trip() {
        // Would catch an azimuth/elevation pair that does not give back the direction (the
        // panel's drag values would then turn a light when only touched).
        for d in [Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.3, -0.8, 0.5), Vec3::new(-0.7, 0.1, -0.2), Vec3::new(0.0, 0.0, -1.0), Vec3::X] {
            let d = d.normalize();
            let (az, el) = to_angles(d);
            assert!(from_angles(az, el).distance(d) < 1e-5, "{d} -> ({az}, {el}) -> {}", from_angles(az, el));
        }
        assert!(from_angles(0.0, 0.0).distance(Vec3::NEG_Z) < 1e-6);
        // A rect's turn about its normal: the up it gives is perpendicular and turns back.
        for d in [Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.3, -0.8, 0.5).normalize(), Vec3::Z] {
            for deg in [0.0, 37.0, -120.0, 179.0] {
                let up = rect_up_turned(d, deg);
                assert!(up.dot(d).abs() < 1e-5 && (up.length() - 1.0).abs() < 1e-5);
                assert!((rect_turn(d, up) - deg).abs() < 1e-3, "{d} {deg} -> {}", rect_turn(d, up));
            }
        }
    }
}
