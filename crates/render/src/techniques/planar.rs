//! `planar`: planar projected shadows (TECHNIQUES.md §1; Blinn 1988, "Me and my (fake)
//! shadow"). Every occluder is flattened onto a receiver plane by one matrix and drawn there:
//!
//! - the matrix is `T(l_p) · Rᵀ · P(f) · R · T(−l_p)`: move the light's foot `l_p` on the plane
//!   to the origin, rotate the plane's normal onto +Z, project along Z from the light at height
//!   `f` onto Z = 0, and undo both; a directional light projects along its direction instead
//!   (the limit f → ∞, oblique when the sun is not overhead);
//! - per receiver, the receiver is drawn first with depth test `Equal` against the scene,
//!   writing stencil 1 where it is what the camera sees; the flattened occluders are then drawn
//!   with stencil test `equal 1` and op `increment`, so the first fragment on a pixel darkens it
//!   and every later one (overlapping triangles, overlapping occluders) fails: no double
//!   blending (`stencil=off` shows what happens without);
//! - occluder parts below the plane or beyond the light are discarded (their height above the
//!   plane is interpolated over the original triangle);
//! - receivers are the scene's flat objects (a `plane` mesh, or any mesh in one plane), one
//!   stencil pass each; lights are additive (one visibility layer each).
//!
//! The shadow darkens the receiver's visibility to `1 − opacity`. Hard, and defined on the
//! receivers only: elsewhere visibility is 1, so `compare` scores this technique on plane-
//! receiver pixels alone (the JSON says so).

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Quat, Vec3, Vec4};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, UniformRing, bind_group_layout, dynamic_uniform_entry, pipeline_layout,
    stencil_pass,
};
use crate::scene_gpu::VERTEX_LAYOUT;
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};

crate::choice! {
    /// `stencil` of PlanarParams.
    pub enum PlanarStencil {
        /// `once`.
        Once = "once",
        /// `off`.
        Off = "off",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct PlanarParams {
        opacity: f32 = "1", Float(0.0, 1.0), "how much of the light the shadow takes away (1: none left, the hard-shadow answer)";
        stencil: PlanarStencil = "once", Choice, "once: stencil equal-then-increment darkens each pixel once; off: overlaps darken again (double blending)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = PlanarParams::SPECS;

/// `planar`'s registry entry: hard, scored against the hard reference on plane-receiver
/// pixels only, with the stencil's blend-once teaching views.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "planar",
    description: "planar projected shadows: occluders flattened onto each plane receiver by a projection matrix, stencilled once per pixel (defined on plane receivers only: visibility 1 elsewhere, scored on plane pixels)",
    reference: Reference::Hard,
    scored: Scored::PlaneReceivers,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[PLANAR_STRUCT],
    views: &[
        TeachingView {
            slug: "double-blending",
            caption: "planar with stencil=off at opacity 0.5: overlapping projected triangles darken again and again",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("stencil=off"), ViewSet::Value("opacity=0.5")],
        },
        TeachingView {
            slug: "blend-once",
            caption: "planar with the stencil (equal, then increment) at opacity 0.5: every shadowed pixel darkened exactly once",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("opacity=0.5")],
        },
    ],
};

const OWN: &str = include_str!("../shaders/planar.wgsl");

fn source() -> String {
    crate::shaders::scene_pass(OWN)
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("planar", source())]
}

/// Matches `Planar` in `shaders/planar.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct PlanarGpu {
    /// World to world, column-major: flattens a point onto the plane along its ray from the
    /// light ([`planar_projection`]).
    pub projection: [[f32; 4]; 4],
    /// The receiver plane `(n, d)`, n · x + d = 0 with n unit and facing the light
    /// ([`orient_to_light`]).
    pub plane: [f32; 4],
    /// 1 − opacity (what the visibility is multiplied by), the light's height above the plane
    /// in world units (`f32::MAX` for a directional light), unused, unused.
    pub params: [f32; 4],
}

/// [`PlanarGpu`]'s layout, checked against `Planar` in `planar.wgsl`.
pub const PLANAR_STRUCT: SharedStruct = crate::shared::shared_struct!(PlanarGpu as "Planar" {
    projection, plane, params
});

/// The plane `(n, d)` turned so that the light is on its positive side, and the light's height
/// above it (`f32::INFINITY` for a directional light); None when the light lies in the plane or
/// shines along it.
pub fn orient_to_light(plane: Vec4, light: Vec4) -> Option<(Vec4, f32)> {
    let n = plane.truncate();
    if light.w != 0.0 {
        let f = n.dot(light.truncate()) + plane.w;
        if f.abs() < 1e-6 {
            return None;
        }
        Some((plane * f.signum(), f.abs()))
    } else {
        let c = n.dot(-light.truncate());
        if c.abs() < 1e-6 {
            return None;
        }
        Some((plane * c.signum(), f32::INFINITY))
    }
}

/// The projection onto `plane` (n unit, light on its positive side: see [`orient_to_light`])
/// from `light` (`xyz`, `w = 1`: a point; `w = 0`: the direction light travels).
/// `T(l_p) · Rᵀ · P · R · T(−l_p)`.
pub fn planar_projection(plane: Vec4, light: Vec4) -> Mat4 {
    let n = plane.truncate();
    let r = Mat4::from_quat(Quat::from_rotation_arc(n, Vec3::Z));
    if light.w != 0.0 {
        let l = light.truncate();
        let f = n.dot(l) + plane.w;
        let lp = l - n * f;
        // P(f): (x, y, z) -> (x, y, 0) / (1 - z / f), the light at (0, 0, f).
        let p = Mat4::from_cols(
            Vec4::X,
            Vec4::Y,
            Vec4::new(0.0, 0.0, 0.0, -1.0 / f),
            Vec4::W,
        );
        Mat4::from_translation(lp) * r.transpose() * p * r * Mat4::from_translation(-lp)
    } else {
        // Parallel projection along the light's direction d (in the rotated frame, d.z < 0):
        // (x, y, z) -> (x - d.x z / d.z, y - d.y z / d.z, 0).
        let d = r.transform_vector3(light.truncate());
        let o = -n * plane.w;
        let p = Mat4::from_cols(
            Vec4::X,
            Vec4::Y,
            Vec4::new(-d.x / d.z, -d.y / d.z, 0.0, 0.0),
            Vec4::W,
        );
        Mat4::from_translation(o) * r.transpose() * p * r * Mat4::from_translation(-o)
    }
}

/// One stencil pass: a light and a receiver, and its slot in the uniform ring.
struct Pass {
    light: usize,
    receiver: usize,
}

/// The technique: per light and plane receiver one stencil pass of the flattened occluders.
struct Planar {
    opacity: f32,
    layout: wgpu::BindGroupLayout,
    receiver: wgpu::RenderPipeline,
    shadow: wgpu::RenderPipeline,
    passes: Vec<Pass>,
    uniforms: UniformRing<PlanarGpu>,
    /// Over `uniforms` (made again when the ring grows).
    bind_group: wgpu::BindGroup,
}

/// The receiver pass (depth `Equal`, stencil := 1) and the flattened occluders (stencil
/// `equal 1`, then `increment` with `once`, multiplying visibility by `1 − opacity`).
fn pipelines(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    layout: &wgpu::BindGroupLayout,
    once: bool,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    let module = gpu.shader("planar", &source());
    let pl = pipeline_layout(gpu, "planar", &[Some(&layouts.frame), Some(layout)]);
    let keep = wgpu::StencilOperation::Keep;
    let face = |compare, pass_op| wgpu::StencilFaceState {
        compare,
        fail_op: keep,
        depth_fail_op: keep,
        pass_op,
    };
    let pipeline = |label,
                    vertex,
                    fragment,
                    depth: wgpu::CompareFunction,
                    stencil: wgpu::StencilFaceState,
                    blend: Option<wgpu::BlendState>,
                    write_mask: wgpu::ColorWrites| {
        PipelineDesc {
            label,
            layout: &pl,
            module: &module,
            vertex,
            buffers: &[Some(VERTEX_LAYOUT)],
            primitive: Default::default(), // both faces: the shadow's winding may flip
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(false),
                depth_compare: Some(depth),
                stencil: wgpu::StencilState {
                    front: stencil,
                    back: stencil,
                    read_mask: 0xff,
                    write_mask: 0xff,
                },
                bias: Default::default(),
            }),
            fragment: Some(fragment),
            targets: &[Some(wgpu::ColorTargetState {
                format: VISIBILITY_FORMAT,
                blend,
                write_mask,
            })],
        }
        .build(gpu)
    };
    let receiver = pipeline(
        "planar receiver",
        "vs_scene",
        "fs_receiver",
        wgpu::CompareFunction::Equal,
        face(
            wgpu::CompareFunction::Always,
            wgpu::StencilOperation::Replace,
        ),
        None,
        wgpu::ColorWrites::empty(),
    );
    // Multiply: visibility *= (1 - opacity).
    let multiply = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::Src,
        operation: wgpu::BlendOperation::Add,
    };
    let shadow = pipeline(
        "planar shadow",
        "vs_shadow",
        "fs_shadow",
        wgpu::CompareFunction::Always,
        face(
            wgpu::CompareFunction::Equal,
            if once {
                wgpu::StencilOperation::IncrementClamp
            } else {
                keep
            },
        ),
        Some(wgpu::BlendState {
            color: multiply,
            alpha: multiply,
        }),
        wgpu::ColorWrites::RED,
    );
    (receiver, shadow)
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = PlanarParams::from_params(params)?;
    let layout = bind_group_layout(
        gpu,
        "planar",
        &[dynamic_uniform_entry::<PlanarGpu>(
            0,
            wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        )],
    );
    let once = p.stencil == PlanarStencil::Once;
    let (receiver, shadow) = pipelines(gpu, layouts, &layout, once);
    let uniforms = UniformRing::new(gpu, "planar uniforms", 4);
    let bind_group = gpu.bind_group("planar", &layout, &[uniforms.binding()]);
    Ok(Box::new(Planar {
        opacity: p.opacity,
        layout,
        receiver,
        shadow,
        passes: Vec::new(),
        uniforms,
        bind_group,
    }))
}

impl Technique for Planar {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let scene = &ctx.scene.scene;
        let receivers: Vec<(usize, Vec4)> = scene
            .objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| o.flat_plane().map(|p| (i, p)))
            .collect();
        let mut uniforms = Vec::new();
        self.passes.clear();
        for (l, light) in ctx.lights.iter().enumerate() {
            let lv = light.homogeneous_ws();
            for &(r, plane) in &receivers {
                let Some((plane, height)) = orient_to_light(plane, lv) else {
                    continue;
                };
                uniforms.push(PlanarGpu {
                    projection: planar_projection(plane, lv).to_cols_array_2d(),
                    plane: plane.to_array(),
                    params: [1.0 - self.opacity, height.min(f32::MAX), 0.0, 0.0],
                });
                self.passes.push(Pass {
                    light: l,
                    receiver: r,
                });
            }
        }
        if self.uniforms.write(ctx.gpu, &uniforms) {
            self.bind_group =
                ctx.gpu
                    .bind_group("planar", &self.layout, &[self.uniforms.binding()]);
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let scene = ctx.scene;
        for (k, p) in self.passes.iter().enumerate() {
            let s = ctx
                .profiler
                .begin(enc, format!("light {}: receiver {}", p.light, p.receiver));
            {
                let mut pass = stencil_pass(
                    enc,
                    "planar shadow",
                    ctx.layer(p.light),
                    ctx.depth_stencil,
                    0,
                );
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_bind_group(1, &self.bind_group, &[self.uniforms.offset(k)]);
                pass.set_vertex_buffer(0, scene.vertices.slice(..));
                pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.set_stencil_reference(1);
                pass.set_pipeline(&self.receiver);
                pass.draw_indexed(scene.objects[p.receiver].0.clone(), 0, 0..1);
                pass.set_pipeline(&self.shadow);
                for (i, (range, _)) in scene.objects.iter().enumerate() {
                    if i != p.receiver {
                        pass.draw_indexed(range.clone(), 0, 0..1);
                    }
                }
            }
            ctx.profiler.end(enc, s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic points in a box (a small LCG; no time seeds).
    fn points(n: usize, lo: Vec3, hi: Vec3) -> Vec<Vec3> {
        let mut s = 0x2545_f491u32;
        let mut next = || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1u32 << 24) as f32
        };
        (0..n)
            .map(|_| lo + (hi - lo) * Vec3::new(next(), next(), next()))
            .collect()
    }

    fn tilted_plane() -> Vec4 {
        // A plane through (0.3, -0.2, 0.1) with a tilted normal.
        let n = Vec3::new(0.2, 1.0, -0.3).normalize();
        n.extend(-n.dot(Vec3::new(0.3, -0.2, 0.1)))
    }

    #[test]
    fn a_point_light_projects_onto_the_plane_along_its_ray() {
        let light = Vec4::new(1.0, 5.0, 2.0, 1.0);
        let (plane, f) = orient_to_light(tilted_plane(), light).expect("light off the plane");
        let n = plane.truncate();
        assert!(f > 0.0 && (n.dot(light.truncate()) + plane.w - f).abs() < 1e-4);
        let m = planar_projection(plane, light);
        let l = light.truncate();
        for p in points(200, Vec3::new(-3.0, 0.5, -3.0), Vec3::new(3.0, 3.5, 3.0)) {
            let h = n.dot(p) + plane.w;
            if h <= 0.0 || h >= f {
                continue;
            }
            let q = m.project_point3(p);
            // On the plane...
            assert!(
                (n.dot(q) + plane.w).abs() < 1e-4,
                "{p} -> {q}: off the plane"
            );
            // ...on the line from the light through p, beyond p.
            let (a, b) = (p - l, q - l);
            assert!(
                a.cross(b).length() < 1e-3 * a.length() * b.length(),
                "{p} -> {q}"
            );
            assert!(a.dot(b) > 0.0 && b.length() >= a.length() - 1e-4);
        }
    }

    #[test]
    fn a_directional_light_projects_along_its_direction() {
        let d = Vec3::new(0.4, -1.0, 0.25).normalize();
        let light = d.extend(0.0);
        let (plane, f) = orient_to_light(tilted_plane(), light).expect("not parallel");
        assert!(f.is_infinite());
        let m = planar_projection(plane, light);
        let n = plane.truncate();
        for p in points(200, Vec3::new(-3.0, 0.5, -3.0), Vec3::new(3.0, 3.5, 3.0)) {
            let q = m.project_point3(p);
            assert!(
                (n.dot(q) + plane.w).abs() < 1e-4,
                "{p} -> {q}: off the plane"
            );
            if n.dot(p) + plane.w <= 0.0 {
                continue; // below the plane: casts nothing (the shader discards it)
            }
            let t = q - p;
            assert!(
                t.cross(d).length() < 1e-4 * (1.0 + t.length()),
                "{p} -> {q}"
            );
            // Towards where the light goes: from the light's side down onto the plane.
            assert!(t.dot(d) >= -1e-5);
        }
    }

    #[test]
    fn a_plane_is_oriented_towards_the_light_and_refused_when_edge_on() {
        let ground = Vec4::new(0.0, 1.0, 0.0, 0.0);
        let below = Vec4::new(0.0, -2.0, 0.0, 1.0);
        let (p, f) = orient_to_light(ground, below).expect("below is fine");
        assert_eq!((p, f), (-ground, 2.0));
        assert!(orient_to_light(ground, Vec4::new(1.0, 0.0, 0.0, 1.0)).is_none());
        assert!(orient_to_light(ground, Vec4::new(1.0, 0.0, 0.0, 0.0)).is_none());
    }
}
