//! The plain data the GPU layer uploads: sphere and line instances, the per-frame globals and
//! their flag bits. The flags' values reach the shaders through [`wgsl_constants`], which is
//! put before every shader's source, so the two sides cannot disagree.

use bytemuck::{Pod, Zeroable};

bitflags::bitflags! {
    /// How a sphere is shaded. No flag: a spacecraft's body.
    #[repr(transparent)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Pod, Zeroable)]
    pub struct SphereFlags: u32 {
        /// Where a spacecraft starts or ends: mostly an outline with a faint fill.
        const GHOST = 1 << 0;
        /// The rotation point: bright and nearly flat.
        const MARKER = 1 << 1;
        /// A dry tank: dull grey with a red rim.
        const DRY = 1 << 2;
    }

    /// How a line segment is drawn. No flag: flat caps.
    #[repr(transparent)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Pod, Zeroable)]
    pub struct LineFlags: u32 {
        const ROUND_CAPS = 1 << 0;
    }

    /// What holds for the whole frame.
    #[repr(transparent)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Pod, Zeroable)]
    pub struct FrameFlags: u32 {
        /// The camera is orthographic (the top view).
        const ORTHOGRAPHIC = 1 << 0;
        /// Analytic coverage of edges (else hard edges).
        const ANALYTIC_AA = 1 << 1;
    }
}

/// One sphere impostor.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SphereInstance {
    pub center: [f32; 3],
    pub radius: f32,
    /// sRGB colour and opacity.
    pub color: [f32; 4],
    pub flags: SphereFlags,
    /// Strength of a white outline (0: none).
    pub outline: f32,
    pub _pad: [f32; 2],
}

/// One line segment (a screen-space quad). Made by [`super::lines::LineBatch`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LineInstance {
    pub p0: [f32; 3],
    pub width_px: f32,
    pub p1: [f32; 3],
    /// Length of a filled arrow head at `p1` (px), 0 for none.
    pub head_px: f32,
    pub c0: [f32; 4],
    pub c1: [f32; 4],
    pub flags: LineFlags,
    /// Dash length (px), 0 for a solid line.
    pub dash_px: f32,
    pub _pad: [f32; 2],
}

/// The per-frame uniforms (`Globals` in shaders/common.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct Globals {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (local frame).
    pub eye: [f32; 3],
    pub flags: FrameFlags,
    /// width, height, 1/width, 1/height (px).
    pub viewport: [f32; 4],
    /// xyz: light direction in view space; w: minimum sphere radius (px).
    pub light: [f32; 4],
    /// x: pixel scale of lines.
    pub misc: [f32; 4],
}

const _: () = assert!(size_of::<SphereInstance>() == 48);
const _: () = assert!(size_of::<LineInstance>() == 80);
const _: () = assert!(size_of::<Globals>() == 256);
const _: () = assert!(size_of::<SphereFlags>() == 4 && size_of::<LineFlags>() == 4);

fn push_consts<F: bitflags::Flags<Bits = u32>>(out: &mut String, prefix: &str) {
    for (name, flag) in F::all().iter_names() {
        out.push_str(&format!("const {prefix}_{name}: u32 = {}u;\n", flag.bits()));
    }
}

/// The flags as WGSL constants (`SPHERE_GHOST`, `LINE_ROUND_CAPS`, `FRAME_ORTHOGRAPHIC`, ...).
pub(crate) fn wgsl_constants() -> String {
    let mut s = String::from("// Generated from src/render/cpu/style.rs.\n");
    push_consts::<SphereFlags>(&mut s, "SPHERE");
    push_consts::<LineFlags>(&mut s, "LINE");
    push_consts::<FrameFlags>(&mut s, "FRAME");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHADERS: [&str; 3] = [
        include_str!("../../../shaders/common.wgsl"),
        include_str!("../../../shaders/sphere.wgsl"),
        include_str!("../../../shaders/line.wgsl"),
    ];

    #[test]
    fn the_shaders_use_the_generated_flags_and_no_others() {
        let consts = wgsl_constants();
        assert!(consts.contains("const SPHERE_GHOST: u32 = 1u;"), "{consts}");
        assert!(consts.contains("const SPHERE_DRY: u32 = 4u;"), "{consts}");
        assert!(
            consts.contains("const FRAME_ANALYTIC_AA: u32 = 2u;"),
            "{consts}"
        );
        let text = SHADERS.concat();
        let defined: Vec<&str> = consts
            .lines()
            .filter_map(|l| l.strip_prefix("const "))
            .filter_map(|l| l.split(':').next())
            .collect();
        // Every flag is used by a shader, and every flag a shader names is generated.
        for name in &defined {
            assert!(text.contains(name), "{name} is not used by the shaders");
        }
        for word in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            // (`SPHERE_*` in a comment names them all.)
            let named = ["SPHERE_", "LINE_", "FRAME_"]
                .iter()
                .any(|p| word.starts_with(p));
            if named && !word.ends_with('_') {
                assert!(defined.contains(&word), "{word} is not a generated flag");
            }
        }
        // The shaders define no flag values of their own.
        assert!(!text.contains("const SPHERE_") && !text.contains("const FRAME_"));
    }
}
