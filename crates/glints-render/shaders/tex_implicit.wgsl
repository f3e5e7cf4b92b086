// Forward path: material texture lookups with the rasterizer's implicit derivatives (the
// explicit ones are ignored; material_tex.wgsl).
fn tex_read_base_color(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSample(tex_base_color, tex_sampler, uv); }
fn tex_read_metal_rough(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSample(tex_metal_rough, tex_sampler, uv); }
fn tex_read_normal(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSample(tex_normal, tex_sampler, uv); }
fn tex_read_lean(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSample(tex_lean, tex_sampler, uv); }
fn tex_read_lean_cross(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSample(tex_lean_cross, tex_sampler, uv); }
