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
    pub cos_inner: f32,
    pub _p: [f32; 3],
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

impl LightGpu {
    pub fn from_light(l: &Light) -> Self {
        let radiance = (l.color * l.intensity).into();
        let mut g = LightGpu { position: [0.0; 3], kind: 0, radiance, range: 1.0, direction: [0.0, -1.0, 0.0], cos_outer: 0.0, cos_inner: 1.0, _p: [0.0; 3] };
        match l.kind {
            LightKind::Point { position, range } => {
                g.position = position.into();
                g.range = range;
            }
            LightKind::Spot { position, direction, range, inner_deg, outer_deg } => {
                g.kind = 1;
                g.position = position.into();
                g.direction = direction.into();
                g.range = range;
                g.cos_outer = outer_deg.to_radians().cos();
                // smoothstep needs edge0 < edge1: keep inner strictly inside outer.
                g.cos_inner = inner_deg.to_radians().cos().max(g.cos_outer + 1e-4);
            }
            LightKind::Directional { direction } => {
                g.kind = 2;
                g.direction = direction.into();
            }
        }
        g
    }
}
