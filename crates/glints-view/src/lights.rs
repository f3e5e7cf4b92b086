//! Light editing (the viewer's Lights panel): a scene's lights with an on/off flag each, and
//! the edits the panel makes, applied without a window so they can be tested. Every edit keeps
//! the light valid for the renderer: numbers are clamped to the ranges below (the same ranges
//! the scene file accepts, with upper bounds so a drag cannot run away), and an edit that has no
//! meaning (a non-finite number, a zero direction, an index past the list) is refused with a
//! message and changes nothing, so no NaN ever reaches the light buffer.

use glam::Vec3;
use glints_render::scene::{Light, LightKind};

/// Intensity range: W/sr for point and spot lights, W/m² for directional ones.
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
/// At most this many lights: the per-tile light lists grow with the count (at 4K, 256 lights
/// take 32 400 tiles × 257 × 4 B = 33 MB).
pub const MAX_LIGHTS: usize = 256;

/// The light types the panel can add.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewLight {
    Point,
    Spot,
    Directional,
}

impl NewLight {
    pub const ALL: [NewLight; 3] = [NewLight::Point, NewLight::Spot, NewLight::Directional];
    pub fn name(self) -> &'static str {
        match self {
            NewLight::Point => "point",
            NewLight::Spot => "spot",
            NewLight::Directional => "directional",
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
    /// Point and spot lights: metres.
    Position(usize, Vec3),
    /// Spot and directional lights: where the light travels (normalized here).
    Direction(usize, Vec3),
    /// Point and spot lights: metres.
    Range(usize, f32),
    /// Spot lights: inner and outer cone half-angles, degrees.
    Cone(usize, f32, f32),
    Color(usize, Vec3),
    /// W/sr (point, spot) or W/m² (directional).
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
        _ => "W/sr",
    }
}

/// The type's name, as the panel and the scene file write it.
pub fn kind_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
        LightKind::Directional { .. } => "directional",
    }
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
                let kind = match kind {
                    NewLight::Point => LightKind::Point { position: pos, range: (10.0 * d).clamp(RANGE_MIN, RANGE_MAX) },
                    NewLight::Spot => LightKind::Spot { position: pos, direction: towards, range: (10.0 * d).clamp(RANGE_MIN, RANGE_MAX), inner_deg: 20.0, outer_deg: 30.0 },
                    NewLight::Directional => LightKind::Directional { direction: Vec3::new(-0.3, -1.0, -0.2).normalize() },
                };
                // About 3 W/m² at the centre, like the built-in scenes: I = E d² for point and spot.
                let intensity = match kind {
                    LightKind::Directional { .. } => 3.0,
                    _ => (3.0 * d * d).min(INTENSITY_MAX),
                };
                self.lights.push(EditLight { light: Light { kind, color: Vec3::ONE, intensity }, on: true });
            }
            LightEdit::Remove(i) => {
                self.lights.remove(at(i)?);
            }
            LightEdit::SetOn(i, on) => self.lights[at(i)?].on = on,
            LightEdit::Position(i, p) => {
                let p = finite(p, "position")?.clamp(Vec3::splat(-POSITION_MAX), Vec3::splat(POSITION_MAX));
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Point { position, .. } | LightKind::Spot { position, .. } => *position = p,
                    LightKind::Directional { .. } => return Err(format!("light {}: a directional light has no position (it is at infinity); edit its direction", i + 1)),
                }
            }
            LightEdit::Direction(i, d) => {
                let d = direction(d)?;
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Spot { direction, .. } | LightKind::Directional { direction } => *direction = d,
                    LightKind::Point { .. } => return Err(format!("light {}: a point light shines every way; it has no direction", i + 1)),
                }
            }
            LightEdit::Range(i, r) => {
                let r = finite_f(r, "range")?.clamp(RANGE_MIN, RANGE_MAX);
                match &mut self.lights[at(i)?].light.kind {
                    LightKind::Point { range, .. } | LightKind::Spot { range, .. } => *range = r,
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
        };
        v && l.color.is_finite() && l.color.min_element() >= 0.0 && l.intensity.is_finite() && l.intensity >= 0.0
    }

    fn three() -> LightList {
        let mut l = LightList::default();
        for kind in NewLight::ALL {
            l.apply(LightEdit::Add { kind, centre: Vec3::new(0.0, 0.5, 0.0), radius: 1.0 }).unwrap();
        }
        l
    }

    #[test]
    fn added_lights_are_valid_and_light_the_centre() {
        // Would catch a new light that points away from the scene, sits inside it, or has a
        // zero / runaway intensity.
        let l = three();
        assert_eq!(l.lights.iter().map(|l| kind_name(&l.light.kind)).collect::<Vec<_>>(), ["point", "spot", "directional"]);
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
                LightKind::Spot { position, direction, .. } => assert!(direction.dot((c - position).normalize()) > 0.999, "the spot misses the centre"),
                LightKind::Directional { direction } => assert!(direction.y < -0.5, "a directional light from below"),
            }
        }
    }

    #[test]
    fn edits_clamp_to_the_documented_ranges_and_never_make_nan() {
        // Would catch an edit that lets a value out of its range (a negative intensity, a range
        // of 0, inner > outer, outer >= 90) or a NaN / zero vector reaching the light.
        let mut l = three();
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
            LightEdit::Remove(3),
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
        let mut l = three();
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
    }
}
