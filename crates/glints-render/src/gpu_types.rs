//! Rust mirrors of the WGSL uniform/storage structs of `shaders/view.wgsl` and `scene.wgsl`.
//! A test parses the WGSL with naga and compares every member's offset and the struct size.

use crate::scene::{Light, LightKind};

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameGpu {
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 3],
    pub light_count: u32,
    pub viewport: [f32; 2],
    pub exposure: f32,
    pub tonemap: u32,
    pub background: [f32; 3],
    pub cull_tiles_x: u32,
    /// The environment's per-frame values (`Frame.env`, env_light.wgsl and tonemap.wgsl).
    pub env: crate::env_gpu::EnvInfoGpu,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightGpu {
    pub position: [f32; 3],
    pub kind: u32,
    pub radiance: [f32; 3],
    pub range: f32,
    pub direction: [f32; 3],
    pub cos_outer: f32,
    /// Rect: half the width along the width edge; disk: radius × a unit vector in its plane.
    pub axis_x: [f32; 3],
    pub cos_inner: f32,
    /// Rect: half the height along the height edge; disk: radius × unit, ⟂ axis_x.
    pub axis_y: [f32; 3],
    /// Bounding radius of the emitter around `position` (rect half-diagonal, disk and sphere
    /// radius; 0 for point, spot, directional): culling adds it to the range.
    pub radius: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectGpu {
    pub model: [[f32; 4]; 4],
    pub normal_mat: [[f32; 4]; 4],
    pub material: u32,
    /// Index in the scene's draw order (the visibility buffer's draw id).
    pub draw: u32,
    /// Word of the mesh's first index in the scene geometry buffer.
    pub index_word: u32,
    pub base_vertex: u32,
}

/// `TileInfo` of visibility_layout.wgsl (classify.wgsl, lighting.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TileInfoGpu {
    pub n_tiles: u32,
    pub tiles_x: u32,
    pub width: u32,
    pub height: u32,
    pub method: u32,
    pub material: u32,
    pub _p: [u32; 2],
}
/// Edge of a deferred tile in pixels (workgroup 16 x 16).
pub const TILE: u32 = 16;

/// `Light.kind` of lights.wgsl. Area kinds are LIGHT_RECT + the contract's `AREA_*` shape.
pub const LIGHT_POINT: u32 = 0;
pub const LIGHT_SPOT: u32 = 1;
pub const LIGHT_DIRECTIONAL: u32 = 2;
pub const LIGHT_RECT: u32 = 3;
pub const LIGHT_DISK: u32 = 4;
pub const LIGHT_SPHERE: u32 = 5;

impl LightGpu {
    pub fn from_light(l: &Light) -> Self {
        // Area lights: radiance L = P / (π A) (Light::area_radiance); the others: as given.
        let scale = if l.kind.is_area() { l.area_radiance() } else { l.intensity };
        let radiance = (l.color * scale).into();
        let mut g = LightGpu { position: [0.0; 3], kind: LIGHT_POINT, radiance, range: 1.0, direction: [0.0, -1.0, 0.0], cos_outer: 0.0, axis_x: [0.0; 3], cos_inner: 1.0, axis_y: [0.0; 3], radius: 0.0 };
        match l.kind {
            LightKind::Point { position, range } => {
                g.position = position.into();
                g.range = range;
            }
            LightKind::Spot { position, direction, range, inner_deg, outer_deg } => {
                g.kind = LIGHT_SPOT;
                g.position = position.into();
                g.direction = direction.into();
                g.range = range;
                g.cos_outer = outer_deg.to_radians().cos();
                // smoothstep needs edge0 < edge1: keep inner strictly inside outer.
                g.cos_inner = inner_deg.to_radians().cos().max(g.cos_outer + 1e-4);
            }
            LightKind::Directional { direction } => {
                g.kind = LIGHT_DIRECTIONAL;
                g.direction = direction.into();
            }
            LightKind::Rect { position, direction, up, width, height, range } => {
                // Width along up × direction, so that cross(axis_x, axis_y) = direction, the
                // emitting side (the contract's one-sided rect).
                let ex = up.cross(direction).normalize() * (0.5 * width);
                let ey = up * (0.5 * height);
                g.kind = LIGHT_RECT;
                g.position = position.into();
                g.direction = direction.into();
                g.axis_x = ex.into();
                g.axis_y = ey.into();
                g.radius = (ex + ey).length();
                g.range = range;
            }
            LightKind::Disk { position, direction, radius, range } => {
                let t = direction.any_orthonormal_vector();
                g.kind = LIGHT_DISK;
                g.position = position.into();
                g.direction = direction.into();
                g.axis_x = (t * radius).into();
                g.axis_y = (direction.cross(t) * radius).into();
                g.radius = radius;
                g.range = range;
            }
            LightKind::Sphere { position, radius, range } => {
                g.kind = LIGHT_SPHERE;
                g.position = position.into();
                g.radius = radius;
                g.range = range;
            }
        }
        g
    }
}
