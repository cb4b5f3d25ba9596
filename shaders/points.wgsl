// A swarm's bodies as one-pixel points, splatted by a compute pass: a software rasteriser draws
// 10^6 point primitives one by one, but runs this pass on every core. Each point keeps the
// nearest of the bodies that land on its pixel (16-bit depth over an RGB565 colour, atomicMax of
// the inverted depth, so the result does not depend on the order); the resolve pass then writes
// those pixels with their depth, under the spheres and lines that follow. The positions at t = 0
// are uploaded once; `mvp` moves them by the frame's rigid motion (JGCD eq. 7) and projects them.

struct Splat {
    // Local positions at t = 0 to clip space now.
    mvp: mat4x4<f32>,
    // width, height (pixels), number of points, unused.
    size: vec4<u32>,
};

@group(0) @binding(0) var<uniform> splat: Splat;
// xyz: local position at t = 0; w: its RGB565 colour (bits).
@group(0) @binding(1) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> pixels: array<atomic<u32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= splat.size.z) {
        return;
    }
    let p = points[i];
    let clip = splat.mvp * vec4<f32>(p.xyz, 1.0);
    if (clip.w <= 0.0) {
        return;
    }
    let ndc = clip.xyz / clip.w;
    // Written so that a position that is not a number (every comparison false) is dropped too.
    if (!(abs(ndc.x) < 1.0 && abs(ndc.y) < 1.0 && ndc.z > 0.0 && ndc.z < 1.0)) {
        return;
    }
    let w = splat.size.x;
    let h = splat.size.y;
    let x = min(u32((ndc.x * 0.5 + 0.5) * f32(w)), w - 1u);
    let y = min(u32((0.5 - ndc.y * 0.5) * f32(h)), h - 1u);
    // Nearer is larger; never 0 (an empty pixel).
    let near = 65535u - min(u32(ndc.z * 65534.0), 65534u);
    atomicMax(&pixels[y * w + x], (near << 16u) | (bitcast<u32>(p.w) & 0xffffu));
}
