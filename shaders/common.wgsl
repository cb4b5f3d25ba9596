// Shared by every pivot shader: the per-frame uniforms and colour helpers.
// Colours are written gamma-encoded into an Rgba8Unorm target (the same convention as egui).
// The flag constants (SPHERE_*, LINE_*, FRAME_*) are generated from src/render/cpu/style.rs and put
// before this file.

struct Globals {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    view_proj: mat4x4<f32>,
    // Eye position (world, relative to the scene origin).
    eye: vec3<f32>,
    // FRAME_* bits.
    flags: u32,
    // width, height, 1/width, 1/height (pixels).
    viewport: vec4<f32>,
    // xyz: light direction in view space (towards the light); w: minimum sphere radius (px).
    light: vec4<f32>,
    // x: pixel scale of lines.
    misc: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

// Coverage of an edge at signed distance `d` (pixels, negative inside).
fn orthographic() -> bool {
    return (g.flags & FRAME_ORTHOGRAPHIC) != 0u;
}

fn edge_coverage(d: f32) -> f32 {
    if ((g.flags & FRAME_ANALYTIC_AA) != 0u) {
        return clamp(0.5 - d, 0.0, 1.0);
    }
    return select(0.0, 1.0, d <= 0.0);
}
