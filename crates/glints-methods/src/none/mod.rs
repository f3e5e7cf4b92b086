//! `none`: the plain microfacet material (the thesis's "Lit" baseline). See README.md.

use crate::registry::MethodInfo;

crate::glint_params! {
    /// `none` has no parameters of its own: the base material (roughness, NDF, colour) is it.
    pub struct NoneParams {}
    pad [_unused0, _unused1, _unused2, _unused3]
}

pub const INFO: MethodInfo = MethodInfo::new::<NoneParams>(
    "none",
    "Microfacet specular, no glints (the \"Lit\" baseline)",
    "Cook & Torrance 1982; Walter et al. EGSR 2007 (GGX, Beckmann); Heitz JCGT 2014 (height-correlated Smith)",
    include_str!("none.wgsl"),
    "NonePixel",
    &[],
);
