//! GPU tests: one test binary (one link of wgpu), modules per topic. They run on whatever
//! Vulkan adapter is found — Mesa's lavapipe in CI — and fail loudly when there is none.

mod gpu {
    pub mod support;

    pub mod area;
    mod area_lights;
    mod breakdown;
    mod chermain2020;
    mod chermain2021;
    mod contract;
    mod culling;
    mod deliot2023;
    mod env;
    mod env_glints;
    mod gltf;
    mod hybrid;
    mod golden;
    mod kemppinen2025;
    mod memory;
    pub mod layout;
    mod microfacet;
    mod none;
    pub mod paths;
    mod render;
    mod zirr2016;
    mod wang2016;
    mod wang2020;
    mod zoom;
}
