// Material textures (glTF 2.0 metallic-roughness), group 3 of the forward pass and of the
// deferred lighting pass; made by src/textures.rs. The lookups go through `tex_read_*`, which
// each path defines: tex_implicit.wgsl (forward: textureSample, the rasterizer's derivatives)
// and tex_grad.wgsl (deferred: textureSampleGrad with the analytic UV derivatives). A material without textures binds placeholders and flags 0: every
// lookup is skipped by a branch on a uniform, and the result is the identity (TexSample below).

struct TexInfo {
    // TEX_* bits: which textures are bound.
    flags: u32,
    // glTF normalTexture.scale: multiplies the normal map's x and y.
    normal_scale: f32,
    _p0: u32,
    _p1: u32,
}

@group(3) @binding(0) var tex_base_color: texture_2d<f32>;
@group(3) @binding(1) var tex_metal_rough: texture_2d<f32>;
@group(3) @binding(2) var tex_normal: texture_2d<f32>;
@group(3) @binding(3) var tex_sampler: sampler;
// Storage, not uniform: the deferred lighting pass reads no uniform buffer (renderer
// bindings.rs `lighting_frame`, issue 15).
@group(3) @binding(4) var<storage, read> tex_info: TexInfo;
// LEAN moments of the normal map (Olano & Baker 2010; Chermain et al. 2021 §6; textures.rs
// `lean_moments`): the tangent-space slopes s = (-n_x/n_z, -n_y/n_z) (after normal_scale, about
// the map's mean slope), (s_x, s_y, s_x^2, s_y^2) and s_x s_y, MIP-mapped by averaging, so the
// filtered texel is the mean of the moments over the pixel's footprint.
@group(3) @binding(5) var tex_lean: texture_2d<f32>;
@group(3) @binding(6) var tex_lean_cross: texture_2d<f32>;

const TEX_BASE_COLOR: u32 = 1u;
const TEX_METALLIC_ROUGHNESS: u32 = 2u;
const TEX_NORMAL: u32 = 4u;
const TEX_LEAN: u32 = 8u;
// |rho| of the normal map's slope covariance stays below 1 (as chermain2021's CH21_RHO_MAX).
const TEX_LEAN_RHO_MAX: f32 = 0.99;

// What the textures do at one pixel: multipliers of the material's factors, and the normal.
struct TexSample {
    // Linear base colour multiplier (the sRGB texture is decoded by the sampler).
    color: vec3f,
    // Metallic multiplier (the texture's B channel).
    metallic: f32,
    // Alpha multiplier: G^2, since G scales the perceptual roughness sqrt(alpha) (glTF).
    alpha_scale: f32,
    // Shading normal, world space (the interpolated normal where there is no normal map).
    normal: vec3f,
    // The normal map's slope covariance over the pixel (var_x, var_y, cov_xy), slope^2, in
    // the tangent frame (GlintSurface.slope_cov); 0 without a normal map.
    slope_cov: vec3f,
}

fn tex_sample(uv: vec2f, duv_dx: vec2f, duv_dy: vec2f, n_in: vec3f, t_in: vec4f) -> TexSample {
    var r: TexSample;
    r.color = vec3f(1.0);
    r.metallic = 1.0;
    r.alpha_scale = 1.0;
    let n = normalize(n_in);
    r.normal = n;
    r.slope_cov = vec3f(0.0);
    if (tex_info.flags & TEX_BASE_COLOR) != 0u {
        r.color = tex_read_base_color(uv, duv_dx, duv_dy).rgb;
    }
    if (tex_info.flags & TEX_METALLIC_ROUGHNESS) != 0u {
        let mr = tex_read_metal_rough(uv, duv_dx, duv_dy);
        r.metallic = mr.b;
        r.alpha_scale = mr.g * mr.g;
    }
    if (tex_info.flags & TEX_NORMAL) != 0u {
        // Tangent-space normal (glTF: RGB = 0.5 n + 0.5, x along the tangent, y along the
        // bitangent = cross(n, t) * sign), scaled in x and y, into world space.
        let m = tex_read_normal(uv, duv_dx, duv_dy).xyz * 2.0 - 1.0;
        var t = t_in.xyz - n * dot(n, t_in.xyz);
        if dot(t, t) > 1e-12 {
            t = normalize(t);
            let b = cross(n, t) * select(1.0, -1.0, t_in.w < 0.0);
            let v = t * (m.x * tex_info.normal_scale) + b * (m.y * tex_info.normal_scale) + n * max(m.z, 1e-3);
            if dot(v, v) > 1e-12 {
                r.normal = normalize(v);
            }
        }
    }
    if (tex_info.flags & TEX_LEAN) != 0u {
        // Filtered moments -> covariance E[s s^T] - E[s] E[s]^T (Olano & Baker eq. 4), with the
        // same sampler and derivatives as the normal map. f16 rounding can make a variance
        // slightly negative: clamped at 0, and the correlation at +-TEX_LEAN_RHO_MAX.
        let e = tex_read_lean(uv, duv_dx, duv_dy);
        let exy = tex_read_lean_cross(uv, duv_dx, duv_dy).x;
        let vx = max(e.z - e.x * e.x, 0.0);
        let vy = max(e.w - e.y * e.y, 0.0);
        let cmax = TEX_LEAN_RHO_MAX * sqrt(vx * vy);
        let c = vec3f(vx, vy, clamp(exy - e.x * e.y, -cmax, cmax));
        // Non-finite (a hostile texture cannot give one; NaN fails the comparison): none.
        r.slope_cov = select(vec3f(0.0), c, abs(c) < vec3f(1e30));
    }
    return r;
}

// What the textures made of the material, rounded as 4 x f16 + f32 (both paths apply the same
// rounding, so their materials are equal bit for bit): colour multiplier r, g, b and metallic
// multiplier (f16), alpha multiplier (f32).
fn gmat_encode(color: vec3f, metallic: f32, alpha_scale: f32) -> vec4u {
    return vec4u(pack2x16float(color.rg), pack2x16float(vec2f(color.b, metallic)), bitcast<u32>(alpha_scale), 0u);
}

// The material `m` with the rounded texture multipliers applied (glTF: texture times factor).
fn gmat_apply(m: Material, g: vec4u) -> Material {
    var r = m;
    let rg = unpack2x16float(g.x);
    let bm = unpack2x16float(g.y);
    r.base_color = m.base_color * vec3f(rg, bm.x);
    r.metallic = m.metallic * bm.y;
    // ALPHA_RANGE (glints_methods::material): alpha stays in [0.001, 1].
    r.alpha = clamp(m.alpha * bitcast<f32>(g.z), vec2f(0.001), vec2f(1.0));
    return r;
}
