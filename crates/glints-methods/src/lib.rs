//! # glints-methods — the glint method library
//!
//! Every method is one folder (`src/<id>/`): its WGSL module, its parameter struct and table,
//! presets, its precomputed-data generator if it needs one, and a README. Nothing here knows
//! about windows, scenes or wgpu: another engine can take the WGSL and the tables alone.
//!
//! Conventions (tangent frame, units, the `<id>_prepare` / `<id>_eval` contract) are stated
//! once, at the top of `shaders/common/frame.wgsl`.

pub mod hybrid;
pub mod io;
pub mod ltc;
pub mod lut;
pub mod material;
pub mod params;
pub mod reference;
pub mod registry;
pub mod rng;
pub mod shaders;

pub mod chermain2020;
pub mod chermain2021;
pub mod deliot2023;
pub mod kica2024;
pub mod kemppinen2025;
pub mod none;
pub mod zirr2016;
pub mod shopf;
pub mod wang2016;
pub mod wang2020;

pub use material::{BaseMaterial, Diffuse, MaterialGpu, Ndf};
pub use params::{ParamDesc, ParamError, ParamKind, ParamStruct, ParamValues};
pub use registry::{
    BenchVariant, Contract, Convergence, FlakeLobe, LightSupport, Lights, LutData, LutFormat, LutShape, MethodInfo, MethodKind, PresetDef, PresetError, Randomization, ResourceDesc, SmoothLobe,
    SpeedGoals, baseline, method, methods,
};

/// The registry, `none` first. A new method adds its `INFO` here and nowhere else.
pub(crate) static METHODS: [MethodInfo; 10] = [none::INFO, chermain2020::INFO, deliot2023::INFO, zirr2016::INFO, wang2016::INFO, kica2024::INFO, shopf::INFO, kemppinen2025::INFO, chermain2021::INFO, wang2020::INFO];
