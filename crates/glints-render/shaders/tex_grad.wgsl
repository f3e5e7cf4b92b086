// Deferred lighting (compute, no implicit derivatives): material texture lookups with the
// analytic UV derivatives of the visibility-buffer rebuild (lighting.wgsl).
fn tex_read_base_color(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSampleGrad(tex_base_color, tex_sampler, uv, gx, gy); }
fn tex_read_metal_rough(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSampleGrad(tex_metal_rough, tex_sampler, uv, gx, gy); }
fn tex_read_normal(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSampleGrad(tex_normal, tex_sampler, uv, gx, gy); }
fn tex_read_lean(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSampleGrad(tex_lean, tex_sampler, uv, gx, gy); }
fn tex_read_lean_cross(uv: vec2f, gx: vec2f, gy: vec2f) -> vec4f { return textureSampleGrad(tex_lean_cross, tex_sampler, uv, gx, gy); }
