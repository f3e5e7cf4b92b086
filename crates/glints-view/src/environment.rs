//! The viewer's environment picker (`--env`, the Environment panel), testable without a window:
//! which environment lights the shown scene — the scene's own `[environment]`, none, the
//! procedural sky, a constant radiance or an equirectangular `.hdr` / `.exr` file — with its
//! intensity and rotation (glints_render::env, docs/scene-format.md `[environment]`).

use glam::Vec3;
use glints_render::Scene;
use glints_render::env::{EnvSource, Environment};

/// Largest intensity multiplier the picker takes (the scene format's bound).
pub const INTENSITY_MAX: f32 = 1e6;
/// Largest constant radiance per channel the picker takes, W/(m² sr).
pub const CONSTANT_MAX: f32 = 1e4;

/// Where the environment comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The scene's own `[environment]` (none for the comparison and night scenes).
    Scene,
    /// No environment, whatever the scene says.
    Off,
    Sky,
    Constant,
    File,
}

impl Source {
    pub const ALL: [Source; 5] = [Source::Scene, Source::Off, Source::Sky, Source::Constant, Source::File];
    pub fn name(self) -> &'static str {
        match self {
            Source::Scene => "scene's own",
            Source::Off => "off",
            Source::Sky => "sky",
            Source::Constant => "constant",
            Source::File => "file",
        }
    }
}

/// The picker's state.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvPick {
    pub source: Source,
    /// Constant radiance, W/(m² sr) per channel, [0, CONSTANT_MAX], default 1 (the white furnace).
    pub constant: [f32; 3],
    /// The .hdr / .exr file of `Source::File` (relative to the working folder).
    pub file: String,
    /// Radiance multiplier, [0, INTENSITY_MAX], default 1.
    pub intensity: f32,
    /// Turn about +y, degrees, [-360, 360], default 0.
    pub rotation_deg: f32,
}

impl Default for EnvPick {
    fn default() -> Self {
        Self { source: Source::Scene, constant: [1.0; 3], file: String::new(), intensity: 1.0, rotation_deg: 0.0 }
    }
}

impl EnvPick {
    /// The picker at start: `--env` (sky or a file), else the scene's own.
    pub fn from_env(e: Option<&Environment>) -> Self {
        let mut p = Self::default();
        if let Some(e) = e {
            match &e.source {
                EnvSource::Sky(_) => p.source = Source::Sky,
                EnvSource::Constant(c) => {
                    p.source = Source::Constant;
                    p.constant = c.to_array();
                }
                EnvSource::File(f) => {
                    p.source = Source::File;
                    p.file = f.display().to_string();
                }
            }
            p.intensity = e.intensity;
            p.rotation_deg = e.rotation_deg;
        }
        p
    }

    /// Clamps the numbers into their ranges (NaN to the defaults).
    pub fn clamp(&mut self) {
        let fix = |x: f32, lo: f32, hi: f32, d: f32| if x.is_finite() { x.clamp(lo, hi) } else { d };
        for c in &mut self.constant {
            *c = fix(*c, 0.0, CONSTANT_MAX, 1.0);
        }
        self.intensity = fix(self.intensity, 0.0, INTENSITY_MAX, 1.0);
        self.rotation_deg = fix(self.rotation_deg, -360.0, 360.0, 0.0);
    }

    /// Sets `scene.environment` from the picker. `Source::Scene` keeps the scene's own with the
    /// picker's intensity and rotation applied on top (its values multiply and add). Errors
    /// name the field (a file that is not .hdr / .exr); a missing or broken file is found at
    /// upload, whose message the viewer shows.
    pub fn apply(&self, scene: &mut Scene) -> Result<(), String> {
        let mut p = self.clone();
        p.clamp();
        let base = match p.source {
            Source::Off => {
                scene.environment = None;
                return Ok(());
            }
            Source::Scene => match scene.environment.take() {
                None => return Ok(()),
                Some(mut e) => {
                    e.intensity *= p.intensity;
                    e.rotation_deg += p.rotation_deg;
                    scene.environment = Some(e);
                    return Ok(());
                }
            },
            Source::Sky => Environment::default(),
            Source::Constant => Environment { source: EnvSource::Constant(Vec3::from(p.constant)), ..Environment::default() },
            Source::File => {
                let f = p.file.trim();
                if f.is_empty() {
                    return Err("environment file: type the path of an equirectangular .hdr or .exr file".into());
                }
                Environment::from_arg(f).map_err(|e| format!("environment file: {e}"))?
            }
        };
        scene.environment = Some(Environment { intensity: p.intensity, rotation_deg: p.rotation_deg, ..base });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::load("sphere").unwrap()
    }

    #[test]
    fn every_source_sets_the_scene_environment() {
        let mut s = scene();
        let mut p = EnvPick { source: Source::Sky, intensity: 2.0, rotation_deg: 30.0, ..EnvPick::default() };
        p.apply(&mut s).unwrap();
        let e = s.environment.clone().unwrap();
        assert!(matches!(e.source, EnvSource::Sky(_)));
        assert_eq!((e.intensity, e.rotation_deg), (2.0, 30.0));
        p.source = Source::Constant;
        p.constant = [0.5, 0.25, 2.0];
        p.apply(&mut s).unwrap();
        assert_eq!(s.environment.as_ref().unwrap().source, EnvSource::Constant(Vec3::new(0.5, 0.25, 2.0)));
        p.source = Source::File;
        p.file = "studio.exr".into();
        p.apply(&mut s).unwrap();
        assert_eq!(s.environment.as_ref().unwrap().source, EnvSource::File("studio.exr".into()));
        p.source = Source::Off;
        p.apply(&mut s).unwrap();
        assert!(s.environment.is_none());
    }

    #[test]
    fn the_scene_source_keeps_its_own_and_scales_it() {
        let mut s = scene();
        s.environment = Some(Environment { intensity: 3.0, rotation_deg: 10.0, ..Environment::default() });
        EnvPick { source: Source::Scene, intensity: 0.5, rotation_deg: 20.0, ..EnvPick::default() }.apply(&mut s).unwrap();
        let e = s.environment.unwrap();
        assert_eq!((e.intensity, e.rotation_deg), (1.5, 30.0));
        // Without one, the scene's own is none.
        let mut s = scene();
        EnvPick::default().apply(&mut s).unwrap();
        assert!(s.environment.is_none());
    }

    #[test]
    fn bad_input_is_clamped_or_refused_by_name() {
        let mut p = EnvPick { source: Source::Constant, constant: [f32::NAN, -1.0, 1e9], intensity: f32::INFINITY, rotation_deg: 1e5, ..EnvPick::default() };
        p.clamp();
        assert_eq!(p.constant, [1.0, 0.0, CONSTANT_MAX]);
        assert_eq!((p.intensity, p.rotation_deg), (1.0, 360.0));
        let mut s = scene();
        let e = EnvPick { source: Source::File, file: "sky.png".into(), ..EnvPick::default() }.apply(&mut s).unwrap_err();
        assert!(e.contains("environment file") && e.contains(".hdr"), "{e}");
        let e = EnvPick { source: Source::File, ..EnvPick::default() }.apply(&mut s).unwrap_err();
        assert!(e.contains("environment file"), "{e}");
    }

    #[test]
    fn the_picker_starts_from_env() {
        assert_eq!(EnvPick::from_env(None).source, Source::Scene);
        assert_eq!(EnvPick::from_env(Some(&Environment::default())).source, Source::Sky);
        let f = Environment::from_arg("a.hdr").unwrap();
        let p = EnvPick::from_env(Some(&f));
        assert_eq!((p.source, p.file.as_str()), (Source::File, "a.hdr"));
    }
}
