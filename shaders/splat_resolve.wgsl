// Writes the pixels a swarm's splat pass filled (see points.wgsl) with their colour and depth: a
// full-viewport triangle, so it also draws into a rectangle of a window's pass.

struct Splat {
    mvp: mat4x4<f32>,
    size: vec4<u32>,
};

@group(0) @binding(0) var<uniform> splat: Splat;
@group(0) @binding(1) var<storage, read> pixels: array<u32>;

struct ResolveOut {
    @builtin(position) pos: vec4<f32>,
    // 0 to 1 across the viewport (y down).
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> ResolveOut {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    var o: ResolveOut;
    o.pos = vec4<f32>(xy.x * 2.0 - 1.0, 1.0 - xy.y * 2.0, 0.0, 1.0);
    o.uv = xy;
    return o;
}

struct FragOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

@fragment
fn fs_main(in: ResolveOut) -> FragOut {
    let w = splat.size.x;
    let h = splat.size.y;
    let x = min(u32(in.uv.x * f32(w)), w - 1u);
    let y = min(u32(in.uv.y * f32(h)), h - 1u);
    let v = pixels[y * w + x];
    if (v == 0u) {
        discard;
    }
    let c = v & 0xffffu;
    let rgb = vec3<f32>(f32(c >> 11u) / 31.0, f32((c >> 5u) & 63u) / 63.0, f32(c & 31u) / 31.0);
    var o: FragOut;
    o.color = vec4<f32>(rgb, 1.0);
    o.depth = f32(65535u - (v >> 16u)) / 65534.0;
    return o;
}
