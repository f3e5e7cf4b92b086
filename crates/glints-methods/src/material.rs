//! The base material every method sits on: the `Material` uniform of `common/frame.wgsl`.

/// GPU layout of WGSL `Material` (frame.wgsl). Checked against naga's layout by a test.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialGpu {
    pub base_color: [f32; 3],
    pub metallic: f32,
    pub alpha: [f32; 2],
    pub ndf: u32,
    pub diffuse: u32,
    pub f0_dielectric: f32,
    pub seed: u32,
    pub glints: u32,
    pub _pad: u32,
}

/// Microfacet normal distribution of the base lobe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Ndf {
    #[default]
    Ggx,
    Beckmann,
}

/// Diffuse model of the base material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Diffuse {
    #[default]
    Lambert,
    Burley,
}

/// Base material values with units and ranges; `validate` names the bad field.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseMaterial {
    /// Linear RGB base colour, each channel in [0, 1]. Default (0.8, 0.8, 0.8).
    pub base_color: [f32; 3],
    /// Metalness in [0, 1]. Default 1.
    pub metallic: f32,
    /// Microfacet alpha along tangent and bitangent, each in [0.001, 1]. Default (0.3, 0.3).
    pub alpha: [f32; 2],
    pub ndf: Ndf,
    pub diffuse: Diffuse,
    /// F0 of the dielectric part in [0, 1]. Default 0.04 (index of refraction 1.5).
    pub f0_dielectric: f32,
    /// Material seed (any u32). Default 1.
    pub seed: u32,
}

impl Default for BaseMaterial {
    fn default() -> Self {
        Self {
            base_color: [0.8, 0.8, 0.8],
            metallic: 1.0,
            alpha: [0.3, 0.3],
            ndf: Ndf::Ggx,
            diffuse: Diffuse::Lambert,
            f0_dielectric: 0.04,
            seed: 1,
        }
    }
}

/// Range of a base-material alpha: below 0.001 the lobe is a delta a rasterizer cannot sample.
pub const ALPHA_RANGE: (f32, f32) = (0.001, 1.0);

impl BaseMaterial {
    pub fn validate(&self) -> Result<(), String> {
        let in01 = |name: &str, v: f32| -> Result<(), String> {
            if !v.is_finite() || !(0.0..=1.0).contains(&v) {
                Err(format!("`{name}` = {v} must be a finite number in [0, 1]"))
            } else {
                Ok(())
            }
        };
        for c in self.base_color {
            in01("base_color", c)?;
        }
        in01("metallic", self.metallic)?;
        in01("f0_dielectric", self.f0_dielectric)?;
        for a in self.alpha {
            if !a.is_finite() || a < ALPHA_RANGE.0 || a > ALPHA_RANGE.1 {
                return Err(format!(
                    "`roughness` = {a} must be a microfacet alpha in [{}, {}]",
                    ALPHA_RANGE.0, ALPHA_RANGE.1
                ));
            }
        }
        Ok(())
    }

    pub fn to_gpu(&self, glints_on: bool) -> MaterialGpu {
        MaterialGpu {
            base_color: self.base_color,
            metallic: self.metallic,
            alpha: self.alpha,
            ndf: self.ndf as u32,
            diffuse: self.diffuse as u32,
            f0_dielectric: self.f0_dielectric,
            seed: self.seed,
            glints: u32::from(glints_on),
            _pad: 0,
        }
    }
}
