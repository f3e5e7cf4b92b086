// The environment as the methods see it (issue 21) — the contract's environment entry point,
// after Kneiphof & Klein, "Real-time Image-based Lighting of Glints", EGSR 2025 (CGF,
// doi:10.1111/cgf.70175): the environment is partitioned into ENV_REGIONS regions of
// near-constant radiance (glints-render env.rs `Regions`: how they are chosen); the renderer
// filters each region's indicator function with the material's NDF (like the split sum's
// prefiltered radiance, at n = v = r) and passes, per pixel:
//
// * prob[k]: the probability that one microfacet of the pixel reflects (the mirror direction
//   of wo about its normal lies in) region k; prob sums to 1;
// * level[k]: the region's mean radiance (luminance, any common unit: only ratios matter).
//
// A method's environment entry point returns
//
//     <id>_eval_env(p, px, m, regions: EnvRegions, wo) = G
//
// the factor by which its glints modulate the smooth split-sum specular of the environment
// (the renderer multiplies prefiltered radiance × (F0 A + B) by it): G = Σ_k X_k level[k] /
// Σ_k prob[k] level[k], X_k the method's sampled fraction of microfacets reflecting region k,
// with E[X_k] = prob[k] over the footprint, hence E[G] = 1 and the environment's energy is the
// smooth lobe's. Glints off: 1. A method without an entry point gets 1 from the adapter.

const ENV_REGIONS: u32 = 4u;

struct EnvRegions {
    prob: vec4f,
    level: vec4f,
}
