//! Scene upload: lights, the geometry buffer of every mesh, materials (forward: uniforms per
//! material; deferred: storage arrays and the dispatches per pipeline slot), objects in draw
//! order, and the visibility buffer's limits.

use super::*;
use crate::gpu_types::{LightGpu, ObjectGpu};
use crate::mesh::{MeshKind, Vertex};
use bytemuck::Zeroable;

/// A mesh's place in the scene geometry buffer.
pub(crate) struct GpuMesh {
    /// First index, counted from the start of the index region.
    pub(crate) first_index: u32,
    pub(crate) base_vertex: u32,
    pub(crate) count: u32,
}

pub(crate) struct GpuMaterial {
    pub(crate) method: &'static MethodInfo,
    pub(crate) glints_on: bool,
    pub(crate) bind_group: wgpu::BindGroup,
    /// Group 3: the material's textures (placeholders without).
    pub(crate) textures: wgpu::BindGroup,
}

/// One (method, glints on) of a scene in the deferred path: its lighting pipeline's group 1
/// and its dispatches.
pub(crate) struct DeferredMethod {
    pub(crate) method: &'static MethodInfo,
    pub(crate) glints_on: bool,
    /// Its list and dispatch slot: [`pipeline_slot`].
    pub(crate) index: u32,
    pub(crate) bind_group: wgpu::BindGroup,
    /// One dispatch over the slot's tiles per entry: `(TileInfo.material, the material whose
    /// group 3 it binds)`. Untextured materials share one (NO_MATERIAL, placeholders); each
    /// textured material has its own, which binds its textures.
    pub(crate) dispatches: Vec<(u32, usize)>,
}

/// `TileInfo.material` of a dispatch over the slot's untextured materials (visibility_layout.wgsl).
pub(crate) const NO_MATERIAL: u32 = u32::MAX;
/// Bit 31 of a `material_method` word: the material has textures (visibility_layout.wgsl).
pub(crate) const MATERIAL_TEXTURED: u32 = 1 << 31;

pub(crate) struct GpuObject {
    pub(crate) mesh: MeshKind,
    pub(crate) material: usize,
    pub(crate) bind_group: wgpu::BindGroup,
}

/// The scene's meshes in one buffer: vertices (`Vertex`, 48 bytes), then indices (u32),
/// bound as vertex and index buffers by the raster passes and as storage by deferred lighting.
pub(crate) struct Geometry {
    pub(crate) buffer: wgpu::Buffer,
    /// Byte offset of the index region.
    pub(crate) index_offset: u64,
}

/// A scene uploaded to the GPU. Camera and frame settings are set per frame.
pub struct GpuScene {
    pub(crate) frame_buf: wgpu::Buffer,
    pub(crate) light_buf: wgpu::Buffer,
    pub(crate) meshes: HashMap<MeshKind, GpuMesh>,
    pub(crate) geometry: Geometry,
    pub(crate) materials: Vec<GpuMaterial>,
    /// In draw order (grouped by pipeline); `ObjectGpu::draw` is the index here.
    pub(crate) objects: Vec<GpuObject>,
    /// Every object's `ObjectGpu`, in draw order (deferred classification and lighting).
    pub(crate) objects_storage: wgpu::Buffer,
    pub(crate) light_count: u32,
    /// Per material: its pipeline slot, | MATERIAL_TEXTURED (visibility_layout.wgsl).
    pub(crate) material_method: wgpu::Buffer,
    pub(crate) deferred_methods: Vec<DeferredMethod>,
    /// Why this scene cannot take the deferred path (visibility-buffer limits), if so:
    /// found at upload, returned by a deferred frame.
    pub(crate) deferred_refusal: Option<Error>,
    /// The environment's textures (or the placeholder); its per-frame values are Frame.env.
    pub(crate) env: std::sync::Arc<crate::env_gpu::EnvGpu>,
    pub scene: Scene,
}

impl GpuScene {
    /// How many lights the light buffer holds for the shaders (`Frame.light_count`).
    pub fn light_count(&self) -> u32 {
        self.light_count
    }
}

/// Checks a scene against the visibility buffer's limits (`VIS_MAX_DRAWS` objects,
/// `VIS_MAX_TRIANGLES` triangles per mesh) and the storage-buffer limit for the scene's
/// geometry, which deferred lighting reads. The message names the limit and what to do.
pub fn check_visibility_limits(draws: usize, max_triangles: usize, geometry_bytes: u64, max_binding: u64) -> Result<()> {
    if draws > VIS_MAX_DRAWS {
        return Err(Error::new(format!(
            "--path deferred: the scene has {draws} objects, more than the {VIS_MAX_DRAWS} the visibility buffer can name ({} bits of draw index); merge objects or use --path forward",
            32 - VIS_TRIANGLE_BITS
        )));
    }
    if max_triangles > VIS_MAX_TRIANGLES {
        return Err(Error::new(format!(
            "--path deferred: a mesh of the scene has {max_triangles} triangles, more than the {VIS_MAX_TRIANGLES} the visibility buffer can name ({VIS_TRIANGLE_BITS} bits of triangle index); split the mesh or use --path forward"
        )));
    }
    if geometry_bytes > max_binding {
        return Err(Error::new(format!(
            "--path deferred: the scene's vertices and indices take {geometry_bytes} bytes, above this adapter's storage-buffer limit of {max_binding}, which deferred lighting reads them through; use a smaller scene or --path forward"
        )));
    }
    Ok(())
}

/// Registry index of a method; a hybrid's is the registry's length + its index among the
/// hybrids made (`glints_methods::hybrid::index`, below `HYBRID_MAX`).
pub(crate) fn method_index(m: &MethodInfo) -> u32 {
    let reg = glints_methods::methods();
    match reg.iter().position(|x| x.id == m.id) {
        Some(i) => i as u32,
        None => (reg.len() + glints_methods::hybrid::index(m).unwrap_or(0)) as u32,
    }
}

/// The deferred lighting pipeline of a material's method and glints flag: its bit in the tile
/// sets, its tile list and its indirect dispatch: 2 x registry index, + 1 for glints off
/// (below [`slot_count`]).
pub(crate) fn pipeline_slot(m: &MethodInfo, glints_on: bool) -> u32 {
    2 * method_index(m) + u32::from(!glints_on)
}

impl Renderer {
    /// Replaces an uploaded scene's lights (the viewer's light editing): rewrites the light
    /// buffer in place, or makes a new one when the count changes, and `s.scene.lights`; the
    /// next frame's bind groups and light lists (made per frame) see only these lights. Meshes,
    /// materials and textures stay uploaded.
    pub fn set_lights(&self, s: &mut GpuScene, lights: &[crate::scene::Light]) -> Result<()> {
        let mut gpu: Vec<LightGpu> = lights.iter().map(LightGpu::from_light).collect();
        let count = gpu.len() as u32;
        if gpu.is_empty() {
            gpu.push(bytemuck::Zeroable::zeroed()); // storage buffers cannot be empty
        }
        let bytes: &[u8] = bytemuck::cast_slice(&gpu);
        if s.light_buf.size() == bytes.len() as u64 {
            self.gpu.queue.write_buffer(&s.light_buf, 0, bytes);
        } else {
            s.light_buf = self.gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("lights"),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            });
        }
        s.light_count = count;
        s.scene.lights = lights.to_vec();
        self.gpu.check("updating the scene's lights")
    }

    /// Uploads a scene: meshes, material and object uniforms, lights.
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene> {
        let d = &self.gpu.device;
        let buf = |label: &str, contents: &[u8], usage| d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage });
        use wgpu::BufferUsages as B;
        let frame_buf = buf("frame", bytemuck::bytes_of(&FrameGpu::zeroed()), B::UNIFORM | B::STORAGE | B::COPY_DST);
        let mut lights: Vec<LightGpu> = scene.lights.iter().map(LightGpu::from_light).collect();
        let light_count = lights.len() as u32;
        if lights.is_empty() {
            lights.push(bytemuck::Zeroable::zeroed()); // storage buffers cannot be empty
        }
        let light_buf = buf("lights", bytemuck::cast_slice(&lights), B::STORAGE | B::COPY_DST);
        // Every mesh the objects use, once, in one geometry buffer: vertices, then indices.
        let mut meshes = HashMap::new();
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut max_triangles = 0usize;
        for o in &scene.objects {
            if let std::collections::hash_map::Entry::Vacant(e) = meshes.entry(o.mesh) {
                let m = scene.mesh_data(o.mesh);
                max_triangles = max_triangles.max(m.indices.len() / 3);
                e.insert(GpuMesh { first_index: indices.len() as u32, base_vertex: vertices.len() as u32, count: m.indices.len() as u32 });
                vertices.extend_from_slice(&m.vertices);
                indices.extend_from_slice(&m.indices);
            }
        }
        if vertices.is_empty() {
            vertices.push(Vertex::zeroed()); // buffers cannot be empty
        }
        let index_offset = std::mem::size_of_val(vertices.as_slice()) as u64;
        let mut geo_bytes: Vec<u8> = bytemuck::cast_slice(&vertices).to_vec();
        geo_bytes.extend_from_slice(bytemuck::cast_slice(&indices));
        let geometry = Geometry { buffer: buf("geometry", &geo_bytes, B::VERTEX | B::INDEX | B::STORAGE), index_offset };
        let deferred_refusal = check_visibility_limits(scene.objects.len(), max_triangles, geo_bytes.len() as u64, d.limits().max_storage_buffer_binding_size).err();
        // The filtered region maps only for scenes with glints under the environment.
        let regions = scene.materials.iter().any(|m| m.glints_active() && crate::env_gpu::env_glints(m.method));
        let env = self.env_gpu(scene.environment.as_ref(), regions)?;
        let mut materials = Vec::new();
        for m in &scene.materials {
            m.base.validate().map_err(|e| Error::new(format!("material `{}`: {e}", m.name)))?;
            let mat = buf("material", bytemuck::bytes_of(&m.base.to_gpu(m.glints_active())), B::UNIFORM);
            let params = buf("params", &m.params.to_bytes(), B::UNIFORM);
            let mg = self.method_gpu(m.method)?;
            let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: mat.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: params.as_entire_binding() }];
            entries.extend(mg.views.iter().enumerate().map(|(i, v)| wgpu::BindGroupEntry {
                binding: crate::resources::FIRST_RESOURCE_BINDING + i as u32,
                resource: wgpu::BindingResource::TextureView(v),
            }));
            entries.extend(env.entries(m.method));
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("material"), layout: &mg.layout, entries: &entries });
            self.forward_pipeline(m.method, m.glints_active())?;
            let textures = crate::textures::bind_group(&self.gpu, &self.tex_bgl, m.textures.as_deref());
            materials.push(GpuMaterial { method: m.method, glints_on: m.glints_active(), bind_group, textures });
        }
        let textured: Vec<bool> = scene.materials.iter().map(|m| m.textures.as_ref().is_some_and(|t| t.flags() != 0)).collect();
        // Deferred: every material's data as storage arrays, indexed by the object's material.
        let mat_gpu: Vec<glints_methods::MaterialGpu> = scene.materials.iter().map(|m| m.base.to_gpu(m.glints_active())).collect();
        let materials_storage = buf("materials", bytemuck::cast_slice(&mat_gpu), B::STORAGE);
        let mut mm: Vec<u32> = scene.materials.iter().zip(&textured).map(|(m, &t)| pipeline_slot(m.method, m.glints_active()) | if t { MATERIAL_TEXTURED } else { 0 }).collect();
        if mm.is_empty() {
            mm.push(0); // storage buffers cannot be empty
        }
        let material_method = buf("material method", bytemuck::cast_slice(&mm), B::STORAGE);
        let mut deferred_methods: Vec<DeferredMethod> = Vec::new();
        for (mi, m) in scene.materials.iter().enumerate() {
            // This material's dispatch: its own if textured, else its slot's untextured one.
            let dispatch = if textured[mi] { (mi as u32, mi) } else { (NO_MATERIAL, mi) };
            if let Some(x) = deferred_methods.iter_mut().find(|x| x.method.id == m.method.id && x.glints_on == m.glints_active()) {
                if !x.dispatches.iter().any(|(k, _)| *k == dispatch.0) {
                    x.dispatches.push(dispatch);
                }
                continue;
            }
            // The glints-on and glints-off pipelines of one method read the same group 1.
            if let Some(twin) = deferred_methods.iter().find(|x| x.method.id == m.method.id) {
                let bind_group = twin.bind_group.clone();
                deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_active(), index: pipeline_slot(m.method, m.glints_active()), bind_group, dispatches: vec![dispatch] });
                continue;
            }
            let mg = self.method_gpu(m.method)?;
            // One params slot per material; slots of other methods' materials stay zero (never read).
            let mut bytes = vec![0u8; m.method.params_size.max(16) * scene.materials.len()];
            for (i, other) in scene.materials.iter().enumerate() {
                if other.method.id == m.method.id {
                    let p = other.params.to_bytes();
                    bytes[i * m.method.params_size.max(16)..][..p.len()].copy_from_slice(&p);
                }
            }
            let params = buf("params array", &bytes, B::STORAGE);
            let mut entries = vec![entry(0, materials_storage.as_entire_binding()), entry(1, params.as_entire_binding())];
            entries.extend(mg.views.iter().enumerate().map(|(i, v)| entry(crate::resources::FIRST_RESOURCE_BINDING + i as u32, wgpu::BindingResource::TextureView(v))));
            entries.extend(env.entries(m.method));
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("deferred material"), layout: &mg.deferred_layout, entries: &entries });
            deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_active(), index: pipeline_slot(m.method, m.glints_active()), bind_group, dispatches: vec![dispatch] });
        }
        // Draw order: grouped by pipeline (fewer switches); an object's draw index is its place here.
        let mut order: Vec<usize> = (0..scene.objects.len()).collect();
        order.sort_by_key(|&i| {
            let m = &materials[scene.objects[i].material];
            (m.method.id, m.glints_on)
        });
        let mut objects = Vec::new();
        let mut object_gpu = Vec::new();
        for (draw, &i) in order.iter().enumerate() {
            let o = &scene.objects[i];
            let mesh = &meshes[&o.mesh];
            let g = ObjectGpu {
                model: o.transform.to_cols_array_2d(),
                normal_mat: o.transform.inverse().transpose().to_cols_array_2d(),
                material: o.material as u32,
                draw: draw as u32,
                index_word: (index_offset / 4) as u32 + mesh.first_index,
                base_vertex: mesh.base_vertex,
            };
            let b = buf("object", bytemuck::bytes_of(&g), B::UNIFORM);
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("object"), layout: &self.object_bgl, entries: &[wgpu::BindGroupEntry { binding: 0, resource: b.as_entire_binding() }] });
            objects.push(GpuObject { mesh: o.mesh, material: o.material, bind_group });
            object_gpu.push(g);
        }
        if object_gpu.is_empty() {
            object_gpu.push(ObjectGpu::zeroed()); // storage buffers cannot be empty
        }
        let objects_storage = buf("objects", bytemuck::cast_slice(&object_gpu), B::STORAGE);
        self.gpu.check("uploading the scene")?;
        Ok(GpuScene { frame_buf, light_buf, meshes, geometry, materials, objects, objects_storage, light_count, material_method, deferred_methods, deferred_refusal, env, scene: scene.clone() })
    }

}
