// Lines as screen-space quads, one instance per segment, with analytic anti-aliasing, round or
// flat caps, optional dashes and an optional filled arrow head at the p1 end.

struct LineIn {
    // xyz: start (world); w: width (px).
    @location(0) p0: vec4<f32>,
    // xyz: end (world); w: arrow head length (px), 0 for none.
    @location(1) p1: vec4<f32>,
    @location(2) c0: vec4<f32>,
    @location(3) c1: vec4<f32>,
    // LINE_* bits.
    @location(4) flags: u32,
    // Dash length (px), 0 for solid.
    @location(5) dash: f32,
};

struct LineOut {
    @builtin(position) pos: vec4<f32>,
    // x: along (px from p0), y: across (px), z: length (px).
    @location(0) @interpolate(linear) local: vec3<f32>,
    @location(1) @interpolate(linear) color: vec4<f32>,
    @location(2) @interpolate(flat) params: vec4<f32>,
};

fn clip_near(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    // Move `a` onto the plane w = eps when it is behind the camera.
    let eps = 1e-5;
    if (a.w >= eps) {
        return a;
    }
    let s = (eps - a.w) / (b.w - a.w);
    return mix(a, b, s);
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: LineIn) -> LineOut {
    var o: LineOut;
    let raw0 = g.view_proj * vec4<f32>(inst.p0.xyz, 1.0);
    let raw1 = g.view_proj * vec4<f32>(inst.p1.xyz, 1.0);
    let cl0 = clip_near(raw0, raw1);
    let cl1 = clip_near(raw1, raw0);
    let ndc0 = cl0.xyz / cl0.w;
    let ndc1 = cl1.xyz / cl1.w;
    let half_vp = 0.5 * g.viewport.xy;
    let s0 = ndc0.xy * half_vp;
    let s1 = ndc1.xy * half_vp;
    var d = s1 - s0;
    let len = length(d);
    var t = vec2<f32>(1.0, 0.0);
    if (len > 1e-4) {
        t = d / len;
    }
    let nrm = vec2<f32>(-t.y, t.x);
    let hw = 0.5 * max(inst.p0.w, 1.0);
    let head = inst.p1.w;
    let side = max(hw, 0.45 * head) + 1.5;
    let round = (inst.flags & LINE_ROUND_CAPS) != 0u;
    let cap = select(0.0, hw + 1.5, round);
    let end_sel = f32(vi & 1u);
    let side_sel = f32((vi >> 1u) & 1u) * 2.0 - 1.0;
    let along = mix(-cap, len + cap, end_sel);
    let across = side_sel * side;
    let sp = s0 + t * along + nrm * across;
    let z = mix(ndc0.z, ndc1.z, clamp(along / max(len, 1e-4), 0.0, 1.0));
    o.pos = vec4<f32>(sp / half_vp, z, 1.0);
    if (raw0.w < 1e-5 && raw1.w < 1e-5) {
        o.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
    o.local = vec3<f32>(along, across, len);
    o.color = mix(inst.c0, inst.c1, clamp(along / max(len, 1e-4), 0.0, 1.0));
    // Lines thinner than a pixel are drawn 1 px wide and fainter.
    o.params = vec4<f32>(hw, head, select(0.0, 1.0, round), inst.dash);
    o.color.a = o.color.a * min(inst.p0.w, 1.0);
    return o;
}

@fragment
fn fs_main(in: LineOut) -> @location(0) vec4<f32> {
    let along = in.local.x;
    let across = in.local.y;
    let len = in.local.z;
    let hw = in.params.x;
    let head = min(in.params.y, len);
    let round = in.params.z > 0.5;
    let dash = in.params.w;
    let shaft_end = len - head * 0.7;
    var dist: f32;
    if (round) {
        let a = clamp(along, 0.0, shaft_end);
        dist = length(vec2<f32>(along - a, across));
    } else {
        dist = abs(across);
        if (along > shaft_end) {
            dist = max(dist, hw + 1.0);
        }
    }
    var cov = edge_coverage(dist - hw);
    if (dash > 0.0) {
        let ph = fract(along / (2.0 * dash));
        let dd = (abs(ph - 0.5) - 0.25) * 2.0 * dash;
        cov = cov * edge_coverage(-dd);
    }
    if (head > 0.0) {
        let hb = head * 0.45;
        let pa = vec2<f32>(along - len, abs(across));
        let nlen = sqrt(hb * hb + head * head);
        let sd_side = (pa.x * hb + pa.y * head) / nlen;
        let sd_base = (len - head) - along;
        cov = max(cov, edge_coverage(max(sd_side, sd_base)));
    }
    let a = in.color.a * cov;
    if (a < 0.004) {
        discard;
    }
    return vec4<f32>(in.color.rgb, a);
}
