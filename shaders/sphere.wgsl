// Spheres as ray-cast impostors: one camera-facing quad per instance, the exact silhouette and
// depth computed per pixel, analytic anti-aliasing of the silhouette (no MSAA needed).

struct SphereIn {
    @location(0) center_radius: vec4<f32>,
    @location(1) color: vec4<f32>,
    // SPHERE_* bits (none: a body).
    @location(2) flags: u32,
    // Strength of a white outline.
    @location(3) outline: f32,
};

struct SphereOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) @interpolate(flat) center_r: vec4<f32>,
    // Linear colour (converted once per vertex) and opacity.
    @location(2) @interpolate(flat) color: vec4<f32>,
    @location(3) @interpolate(flat) flags: u32,
    @location(4) @interpolate(flat) outline: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: SphereIn) -> SphereOut {
    var o: SphereOut;
    let corner = vec2<f32>(f32(vi & 1u) * 2.0 - 1.0, f32((vi >> 1u) & 1u) * 2.0 - 1.0);
    let c = (g.view * vec4<f32>(inst.center_radius.xyz, 1.0)).xyz;
    let ortho = orthographic();
    let depth = max(-c.z, 1e-6);
    // World size of one pixel at the sphere's depth.
    let wpp = select(2.0 * depth, 2.0, ortho) / (g.proj[1][1] * g.viewport.y);
    let r = max(inst.center_radius.w, g.light.w * wpp);
    // Silhouette of a sphere in perspective is a bit larger than r on the plane through c.
    let d2 = dot(c, c);
    let grow = select(sqrt(d2 / max(d2 - r * r, 1e-12)), 1.0, ortho);
    let half = r * grow + 1.25 * wpp;
    // The quad faces the eye (perpendicular to the ray to the centre): then it bounds the cone
    // tangent to the sphere, also far off the view axis where the silhouette is an ellipse.
    var right = vec3<f32>(1.0, 0.0, 0.0);
    var upv = vec3<f32>(0.0, 1.0, 0.0);
    if (!ortho) {
        let f = normalize(c);
        var side = cross(f, vec3<f32>(0.0, 1.0, 0.0));
        if (dot(side, side) < 1e-6) {
            side = cross(f, vec3<f32>(1.0, 0.0, 0.0));
        }
        right = normalize(side);
        upv = cross(right, f);
    }
    let p = c + (right * corner.x + upv * corner.y) * half;
    o.pos = g.proj * vec4<f32>(p, 1.0);
    // Camera inside the sphere or behind it: drop the quad.
    if (!ortho && (d2 <= r * r * 1.0001 || c.z > -r)) {
        o.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
    o.view_pos = p;
    o.center_r = vec4<f32>(c, r);
    o.color = vec4<f32>(srgb_to_linear(inst.color.rgb), inst.color.a);
    o.flags = inst.flags;
    o.outline = inst.outline;
    return o;
}

struct FragOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

@fragment
fn fs_main(in: SphereOut) -> FragOut {
    let ortho = orthographic();
    let c = in.center_r.xyz;
    let r = in.center_r.w;
    var ro = vec3<f32>(0.0);
    var rd = normalize(in.view_pos);
    if (ortho) {
        ro = vec3<f32>(in.view_pos.xy, 0.0);
        rd = vec3<f32>(0.0, 0.0, -1.0);
    }
    let oc = ro - c;
    let b = dot(oc, rd);
    let closest2 = max(dot(oc, oc) - b * b, 0.0);
    let dist = sqrt(closest2);
    // Signed distance to the silhouette in pixels.
    let px = max(fwidth(dist), 1e-7);
    let sd = (dist - r) / px;
    let cov = edge_coverage(sd);
    // Most of the quad's corners miss the sphere: leave before any lighting.
    if (cov * in.color.a < 0.004) {
        discard;
    }
    let disc = r * r - closest2;
    let th = -b - sqrt(max(disc, 0.0));
    var hit = ro + rd * th;
    if (disc <= 0.0) {
        hit = ro + rd * (-b);
    }
    let n = normalize(hit - c + vec3<f32>(0.0, 0.0, 1e-9));
    let v = -rd;
    let l = normalize(g.light.xyz);
    let h = normalize(l + v);
    let ndl = dot(n, l);
    let diffuse = clamp(ndl * 0.5 + 0.5, 0.0, 1.0);
    let diffuse2 = diffuse * diffuse;
    // Cheap powers (no pow() per pixel: it is slow on a software rasteriser).
    let s1 = max(dot(n, h), 0.0);
    let s2 = s1 * s1;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let s16 = s8 * s8;
    let spec = s16 * s16 * s16;
    let rv = 1.0 - clamp(dot(n, v), 0.0, 1.0);
    let rim = rv * rv * rv;
    let base = in.color.rgb;
    var lin = base * (0.10 + 0.95 * diffuse2) + vec3<f32>(0.45) * spec + base * rim * 0.35;
    var alpha = in.color.a;
    if ((in.flags & SPHERE_GHOST) != 0u) {
        // Ghost: mostly an outline with a faint fill.
        lin = base * (0.55 + 0.45 * diffuse);
        alpha = in.color.a * (0.30 + 0.70 * smoothstep(0.55, 1.0, dist / r));
    } else if ((in.flags & SPHERE_MARKER) != 0u) {
        // Marker: bright and nearly flat.
        lin = base * (0.55 + 0.55 * diffuse) + vec3<f32>(0.3) * spec;
    } else if ((in.flags & SPHERE_DRY) != 0u) {
        // Dry tank: dull grey body with a red rim.
        let grey = vec3<f32>(0.09, 0.09, 0.10) * (0.25 + 0.9 * diffuse2) + vec3<f32>(0.15) * spec;
        let ring = smoothstep(0.70, 0.80, dist / r);
        lin = mix(grey, vec3<f32>(0.85, 0.05, 0.04), ring);
    }
    // Optional outline (limiting spacecraft, ghosts).
    let outline = in.outline * (1.0 - clamp(abs(sd + 1.2) - 0.6, 0.0, 1.0));
    lin = mix(lin, vec3<f32>(1.0), clamp(outline, 0.0, 1.0));
    var o: FragOut;
    let a = cov * alpha;
    if (a < 0.004) {
        discard;
    }
    // Gamma 2 encoding: close to sRGB and much cheaper than the exact curve.
    o.color = vec4<f32>(sqrt(clamp(lin, vec3<f32>(0.0), vec3<f32>(1.0))), a);
    // Depth of the hit point (only the z and w rows of the projection matter).
    let cz = g.proj[2][2] * hit.z + g.proj[3][2];
    let cw = g.proj[2][3] * hit.z + g.proj[3][3];
    o.depth = clamp(cz / cw, 0.0, 1.0);
    return o;
}
