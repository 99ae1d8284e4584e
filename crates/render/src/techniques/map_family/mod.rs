//! What `shadow-map`, `pcf`, `pcss`, `cube-shadow-map` and `cascaded` share (TECHNIQUES.md §2,
//! §5): per light a depth array of one map (a frustum fitted to the casters, `frustum`: the
//! smallest cone around them for point and spot lights, their rectangle for a sun; or to the
//! whole scene), six cube faces or
//! up to eight cascades (`fit`, pure CPU maths), kept between frames (`atlas`); the depth pass
//! with its cull mode and rasteriser slope bias, and a full-screen visibility pass per light
//! whose filter is the technique's own WGSL (`filter_visibility` in
//! `shaders/shadow_map/<name>.wgsl`) (`pipelines`); the `debug=shadow-map` overlay (`debug`).
//!
//! Biases, all of them zeroable to show their artifact on purpose:
//! * `bias`: constant, in texels: the comparison depth is moved this many times the world size
//!   of one map texel at the receiver towards the light, through the same projection as the
//!   map (one value holds at any scene scale and map size);
//! * `slope_bias`: texels × tan θ (θ between normal and light), in the shader;
//! * `raster_slope_bias`: the depth pass's own slope-scaled depth bias (pipeline state, units
//!   of the rasteriser's maximum depth slope);
//! * `normal_offset`: the lookup moves this many texels along the surface normal, × sin θ;
//! * `cull`: `auto` draws closed objects' back faces only (`scene_gpu::closed_outward`; a lit
//!   surface is then compared with the far side of its own object, no acne at any bias) and
//!   open objects both sides; `none`, `back`, `front` for everything.
//!
//! Per frame only uniforms are written: every light's `ShadowLight` and every face's index sit
//! in two uniform rings bound once with dynamic offsets.

pub mod atlas;
pub mod debug;
mod denoise;
pub mod fit;
pub mod moments;
mod params;
mod pipelines;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use penumbra_scene::{Aabb, Light, LightKind};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::params::Params;
use crate::pass::{UniformRing, colour_attachment, colour_pass, depth_pass};
use crate::shared::SharedStruct;
use crate::technique::{Change, TeachingView, Technique, ViewSection, ViewSet};
use atlas::{LightMap, MapShape};
use debug::{DEBUG_VIEW_STRUCT, DEBUG_WGSL, DebugOverlay, corner_rect, set_corner_viewport};
use fit::{FitInput, LightFaces, MAX_FACES, Projection, SampleFit, pack8, sample_cascades};
use pipelines::Pipelines;

pub use params::{Contact, Cull, Frustum, MapParams};
pub use pipelines::ADDITIVE;

/// Format of the light's depth maps (the depth pass's attachment, read by comparison).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Format of the depth-bits copy (see `shaders/shadow_map/pcss.wgsl`).
pub const DEPTH_BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Format of the depth-bits copy with object ids (single-sample's object-ID map).
pub const DEPTH_IDS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Uint;

/// Matches `ShadowLight` in `shaders/shadow_map/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ShadowLightGpu {
    /// World to clip space of each layer (face or cascade); unused layers identity.
    pub view_proj: [Mat4; MAX_FACES],
    /// 1 for a perspective light frustum (0 orthographic), near, far, the constant `bias`
    /// (world units along the light's view axis).
    pub params: Vec4,
    /// Map size in texels, `slope_bias` (texels × tan θ), `normal_offset` (texels), the world
    /// size of one texel at unit distance (perspective) or anywhere (orthographic).
    pub texel: Vec4,
    /// The member's own filter settings (its [`FilterFn`]'s value for the light).
    pub kernel: Vec4,
    /// The light's position (w = 1), or for a sun the direction its light travels (w = 0).
    pub light_ws: Vec4,
    /// Layers, [`FaceMode`](fit::FaceMode) as a float, the cascades' blend width (a fraction
    /// of a cascade's depth range), the debug tint (0 for none).
    pub faces: Vec4,
    /// Cascades: the far view depth of each, eight values ([`pack8`]).
    pub splits: [Vec4; 2],
    /// Cascades: the world size of a texel in each, eight values.
    pub cascade_texel: [Vec4; 2],
    /// The shadow camera's position (w = 1), for picking a cascade by view depth.
    pub camera_ws: Vec4,
    /// The shadow camera's forward direction (xyz); w the emitter's size for `facet_clip`
    /// (see [`emitter_size`]).
    pub camera_fwd: Vec4,
    /// Contact shadows: samples (0 off; negative: the contact term alone), the march's length
    /// and the thickness (fractions of the distance from the camera), the angle one pixel
    /// spans.
    pub contact: Vec4,
}

/// Matches `DepthFace` in `common.wgsl`: the layer the depth pass draws (x).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct DepthFaceGpu {
    /// x: the layer (face or cascade) being drawn; y, z, w unused.
    pub index: [u32; 4],
}

/// The structs every family member shares with its WGSL.
pub const STRUCTS: &[SharedStruct] = &[
    crate::shared::shared_struct!(ShadowLightGpu as "ShadowLight" {
        view_proj, params, texel, kernel, light_ws, faces, splits, cascade_texel, camera_ws,
        camera_fwd, contact
    }),
    crate::shared::shared_struct!(DepthFaceGpu as "DepthFace" { index }),
    DEBUG_VIEW_STRUCT,
    denoise::DENOISE_STRUCT,
];

/// The artifacts of the family's biases provoked on purpose, from the tuned biases (the
/// report tunes the technique first).
pub const BIAS_ARTIFACTS: &[TeachingView] = &[
    TeachingView {
        slug: "acne",
        caption: "every cure zeroed: bias=0 slope_bias=0 normal_offset=0 cull=none",
        section: ViewSection::Artifact,
        from_tuned: true,
        scene: None,
        sets: &[
            ViewSet::Value("bias=0"),
            ViewSet::Value("slope_bias=0"),
            ViewSet::Value("normal_offset=0"),
            ViewSet::Value("cull=none"),
        ],
    },
    TeachingView {
        slug: "peter-panning",
        caption: "bias=64 texels: the shadow leaves its caster's foot",
        section: ViewSection::Artifact,
        from_tuned: true,
        scene: None,
        sets: &[ViewSet::Value("bias=64")],
    },
    TeachingView {
        slug: "front-faces",
        caption: "cull=front: the depth pass stores every object's back faces (open ones leak light)",
        section: ViewSection::Artifact,
        from_tuned: true,
        scene: None,
        sets: &[ViewSet::Value("cull=front")],
    },
    TeachingView {
        slug: "scene-frustum",
        caption: "frustum=scene: one map fitted to the whole scene, not the casters (coarser texels)",
        section: ViewSection::Artifact,
        from_tuned: true,
        scene: None,
        sets: &[ViewSet::Value("frustum=scene")],
    },
    CONTACT_VIEWS[0],
    CONTACT_VIEWS[1],
];

/// Contact shadows on and alone (every member has `contact`), on `pillars`, where the beams
/// meet the pillars and the map's bias and texels lose the shadow at the joint.
pub const CONTACT_VIEWS: [TeachingView; 2] = [
    TeachingView {
        slug: "contact",
        caption: "contact=on: the map times a short march toward the light through the G-buffer (the shadows at the joints come back)",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: Some("pillars"),
        sets: &[ViewSet::Value("contact=on")],
    },
    TeachingView {
        slug: "contact-only",
        caption: "contact=only: the march alone, no map: what screen-space shadows can see (contacts), and what they cannot (anything the camera does not see, long shadows)",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: Some("pillars"),
        sets: &[ViewSet::Value("contact=only")],
    },
];

/// The size `facet.wgsl`'s `emitter_above` takes for a light: a sphere light's radius, the sine
/// of the sun's angular radius, or 0 for a technique scored as a point light's (`soft` false:
/// the facet's own shadow is then all or nothing, as the hard reference's).
pub fn emitter_size(light: &Light, soft: bool) -> f32 {
    match (soft, light.kind) {
        (false, _) => 0.0,
        (true, LightKind::Directional) => light.angular_radius_deg.to_radians().sin(),
        (true, _) => light.radius,
    }
}

/// The emitter's size as the blocker searches scale it (pcss, single-sample): the tangent of
/// the sun's angular radius, or a sphere light's radius.
pub fn search_extent(light: &Light) -> f32 {
    match light.kind {
        LightKind::Directional => light.angular_radius_deg.to_radians().tan(),
        _ => light.radius,
    }
}

/// The module of a family member: the shared parts, then its own filter.
pub fn source(own: &str) -> String {
    crate::shaders::fullscreen(&crate::shaders::compose(&[
        crate::shaders::FRAME_GROUP,
        &crate::shaders::facet(0, 2),
        include_str!("../../shaders/shadow_map/common.wgsl"),
        own,
    ]))
}

/// A member's modules: its own, and the debug view's.
pub fn shaders_of(name: &'static str, own: &str) -> Vec<(&'static str, String)> {
    vec![
        (name, source(own)),
        ("shadow_map/debug", DEBUG_WGSL.to_string()),
        ("shadow_map/denoise", denoise::denoise_source()),
    ]
}

/// How a family member samples its map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapAccess {
    /// Nearest-texel comparisons only.
    Compare,
    /// Bilinear comparisons (the hardware 2×2 PCF).
    CompareBilinear,
    /// Comparisons plus the depths themselves (the depth pass also writes R32Uint bits).
    CompareAndDepths,
    /// Comparisons, the depths and the nearest object's id (Rg32Uint: bits, id + 1).
    DepthsAndIds,
    /// The depths, and from them the technique's blurred moments (`moments`).
    Moments,
}

impl MapAccess {
    /// The format of the depth pass's colour target, where it has one.
    pub fn bits_format(self) -> Option<wgpu::TextureFormat> {
        match self {
            MapAccess::CompareAndDepths | MapAccess::Moments => Some(DEPTH_BITS_FORMAT),
            MapAccess::DepthsAndIds => Some(DEPTH_IDS_FORMAT),
            _ => None,
        }
    }
}

/// Per-technique filter settings for the `kernel` slot of `ShadowLight`, per light.
pub type FilterFn = Box<dyn Fn(&Light) -> Vec4>;

/// A member's debug views, as the family draws them (the member chooses, by its own names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MapDebug {
    /// None.
    None,
    /// The first light's depth maps in a corner.
    ShadowMap,
    /// The first light's blurred moments in a corner (the filterable maps).
    Moments,
    /// The visibility pass's debug tint, by the member's filter (`faces.w` of `ShadowLight`).
    Tint(f32),
}

/// What makes a family member itself: the family's parameters, its module (the shared parts
/// and its own filter), its `kernel` settings, how it reads its map, its light frusta, its
/// debug view and denoise radius, and the reference it is scored against (hard: the facet's
/// own shadow is all or nothing; area: the facet's plane clips the emitter).
pub struct Member {
    /// The family's parameters as the member has them.
    pub map: MapParams,
    /// The WGSL module: [`source`] of the member's own filter.
    pub module_src: String,
    /// The `kernel` slot per light.
    pub filter: FilterFn,
    /// How it reads its map.
    pub access: MapAccess,
    /// Its light frusta.
    pub projection: Projection,
    /// Its debug view.
    pub debug: MapDebug,
    /// pcss's edge-aware blur radius (0: off).
    pub denoise: u32,
    /// The reference it is scored against.
    pub scored_against: crate::technique::Reference,
}

/// A member from its parameters (what [`MapTechnique`] calls again when they change).
pub type MemberFn = fn(&Params) -> Result<Member, RenderError>;

/// What of a member is pipeline state: equal keys share pipelines, layouts, modules.
#[derive(Clone, Debug, PartialEq)]
struct PipelineKey {
    module_src: String,
    access: MapAccess,
    cull: Cull,
    raster_slope_bias: u32,
    overlay: bool,
    denoise: u32,
}

impl PipelineKey {
    fn of(m: &Member) -> PipelineKey {
        PipelineKey {
            module_src: m.module_src.clone(),
            access: effective_access(m),
            cull: m.map.cull,
            raster_slope_bias: m.map.raster_slope_bias.to_bits(),
            overlay: m.debug == MapDebug::ShadowMap,
            denoise: m.denoise,
        }
    }
}

/// The debug view reads depths too.
fn effective_access(m: &Member) -> MapAccess {
    if m.debug == MapDebug::ShadowMap && m.access == MapAccess::Compare {
        MapAccess::CompareAndDepths
    } else {
        m.access
    }
}

/// One light's faces this frame, as the depth passes and the debug view need them.
struct Faces {
    view_proj: Vec<Mat4>,
    perspective: bool,
    near: f32,
    far: f32,
}

/// A member of the shadow-map family as a technique: its maps, pipelines and uniforms.
pub struct MapTechnique {
    make: MemberFn,
    map: MapParams,
    key: PipelineKey,
    /// Scored against the area reference: the facet's plane clips the emitter (its share above
    /// the plane), else the facet's own shadow is all or nothing.
    soft: bool,
    filter: FilterFn,
    p: Pipelines,
    access: MapAccess,
    projection: Projection,
    debug: Option<DebugOverlay>,
    /// The visibility pass's tint (`MapDebug::Tint`), 0 for none.
    tint: f32,
    /// `MapDebug::Moments` (the filterable maps): their first light's moments in a corner.
    moments_debug: bool,
    /// pcss's `denoise` (radius > 0): each light's visibility blurred edge-aware.
    denoise: Option<denoise::Denoise>,
    maps: Vec<LightMap>,
    /// Per map: a number that changes whenever it is made again.
    map_generation: Vec<u64>,
    /// Per light: its map (its own; accumulating, its layer's).
    map_of: Vec<usize>,
    /// The last prepare's context accumulated.
    accumulating: bool,
    made: u64,
    faces: Vec<Faces>,
    /// Per light: what sample-fitted cascades chose last frame.
    sample_fits: Vec<Option<SampleFit>>,
    lights: UniformRing<ShadowLightGpu>,
    face_slots: UniformRing<DepthFaceGpu>,
    /// Group 2 over both rings (made again when one grows).
    light_bg: wgpu::BindGroup,
}

impl MapTechnique {
    /// A family member's technique: `make` describes the member for `params` (and again
    /// for each change of them, see [`Technique::update`]).
    pub fn create(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        params: &Params,
        make: MemberFn,
    ) -> Result<Box<dyn Technique>, RenderError> {
        let member = make(params)?;
        let map_size = member.map.map_size;
        gpu.check_texture_size("map_size", map_size, map_size)?;
        let key = PipelineKey::of(&member);
        let debug = key.overlay.then(|| DebugOverlay::new(gpu));
        let access = key.access;
        let p = Pipelines::new(gpu, layouts, &member.map, &member.module_src, access);
        let lights = UniformRing::new(gpu, "shadow lights", 1);
        let face_slots = UniformRing::new(gpu, "depth faces", MAX_FACES);
        let light_bg = light_bind_group(gpu, &p, &lights, &face_slots);
        Ok(Box::new(MapTechnique {
            make,
            map: member.map,
            key,
            soft: member.scored_against == crate::technique::Reference::Area,
            filter: member.filter,
            p,
            access,
            projection: member.projection,
            debug,
            tint: match member.debug {
                MapDebug::Tint(t) => t,
                _ => 0.0,
            },
            moments_debug: member.debug == MapDebug::Moments,
            denoise: (member.denoise > 0)
                .then(|| denoise::Denoise::new(gpu, layouts, member.denoise)),
            maps: Vec::new(),
            map_generation: Vec::new(),
            map_of: Vec::new(),
            accumulating: false,
            made: 0,
            faces: Vec::new(),
            sample_fits: Vec::new(),
            lights,
            face_slots,
            light_bg,
        }))
    }

    /// The faces of light `l` for this frame (sample-fitted cascades keep their last fit).
    fn light_faces(&mut self, l: usize, light: &Light, ctx: &FrameContext) -> LightFaces {
        let to_casters = self.map.frustum == params::Frustum::Casters;
        let boxes: Vec<Aabb> = if to_casters {
            ctx.scene.objects.iter().map(|(_, b)| *b).collect()
        } else {
            Vec::new()
        };
        let fit = FitInput {
            camera: ctx.shadow_camera,
            bounds: &ctx.scene.bounds_ws,
            aspect: ctx.view.width as f32 / ctx.view.height as f32,
            casters: to_casters.then_some(boxes.as_slice()),
        };
        let map_size = self.map.map_size;
        match (self.projection, ctx.surface_points) {
            (Projection::Cascaded(c), Some(points))
                if c.to_samples && light.kind == LightKind::Directional && !points.is_empty() =>
            {
                let prev = self.sample_fits[l].as_ref();
                let (faces, fit) = sample_cascades(light, &fit, points, &c, map_size, prev);
                self.sample_fits[l] = Some(fit);
                faces
            }
            _ => self.projection.faces(light, &fit, map_size),
        }
    }

    /// The `ShadowLight` uniform of one light.
    fn uniform(&self, light: &Light, faces: &LightFaces, ctx: &FrameContext) -> ShadowLightGpu {
        let p = &self.map;
        let cam = ctx.shadow_camera;
        let mut view_proj = [Mat4::IDENTITY; MAX_FACES];
        view_proj[..faces.view_proj.len()].copy_from_slice(&faces.view_proj);
        // The debug tint, as the member's filter reads it.
        let tint = self.tint;
        ShadowLightGpu {
            view_proj,
            params: Vec4::new(
                if faces.perspective { 1.0 } else { 0.0 },
                faces.near,
                faces.far,
                p.bias,
            ),
            texel: Vec4::new(
                p.map_size as f32,
                p.slope_bias,
                p.normal_offset,
                faces.texel_unit,
            ),
            kernel: (self.filter)(light),
            light_ws: match light.kind {
                LightKind::Directional => light.direction_ws.extend(0.0),
                _ => light.position_ws.extend(1.0),
            },
            faces: Vec4::new(
                faces.view_proj.len() as f32,
                faces.mode as u32 as f32,
                self.projection.blend(),
                tint,
            ),
            splits: pack8(&faces.splits),
            cascade_texel: pack8(&faces.cascade_texel),
            camera_ws: cam.position_ws.extend(1.0),
            // w: the emitter's size for the facet's clip of it (`facet_clip` in common.wgsl).
            camera_fwd: (cam.target_ws - cam.position_ws)
                .normalize_or(glam::Vec3::NEG_Z)
                .extend(emitter_size(light, self.soft)),
            contact: Vec4::new(
                match p.contact {
                    Contact::Off => 0.0,
                    Contact::On => p.contact_steps as f32,
                    Contact::Only => -(p.contact_steps as f32),
                },
                p.contact_length,
                p.contact_thickness,
                ctx.pixel_angle(),
            ),
        }
    }

    /// Light `l`'s map in `shape`, made again only when its shape changed.
    fn ensure_map(&mut self, gpu: &Gpu, l: usize, shape: MapShape) {
        if self.maps.get(l).is_some_and(|m| m.shape == shape) {
            return;
        }
        let map = LightMap::new(gpu, shape, &self.p);
        self.made += 1;
        if l < self.maps.len() {
            self.maps[l] = map;
            self.map_generation[l] = self.made;
        } else {
            self.maps.push(map);
            self.map_generation.push(self.made);
        }
    }

    fn face_slot(l: usize, f: usize) -> usize {
        l * MAX_FACES + f
    }

    /// Light `l`'s depth passes, one per face or cascade, into its map.
    fn record_depth(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, l: usize) {
        // Far depth, as f32 bits, where nothing was drawn.
        let far_bits = wgpu::Color {
            r: 1.0f32.to_bits() as f64,
            g: 0.0,
            b: 0.0,
            a: 0.0,
        };
        let (m, faces) = (&self.maps[self.map_of[l]], &self.faces[l]);
        let light_off = self.lights.offset(l);
        for (f, depth_view) in m.depth_views.iter().enumerate() {
            let bits = m
                .bits_views
                .as_ref()
                .map(|v| colour_attachment(&v[f], Some(far_bits)));
            let colour: &[Option<wgpu::RenderPassColorAttachment>] = match &bits {
                Some(b) => std::slice::from_ref(b),
                None => &[],
            };
            let mut pass = depth_pass(enc, "shadow depth", depth_view, colour);
            let face_off = self.face_slots.offset(Self::face_slot(l, f));
            pass.set_bind_group(2, &self.light_bg, &[light_off, face_off]);
            // Per-face culling: a cube face draws only the objects in its frustum. `cull=auto`:
            // closed objects' back faces, then open objects' both sides.
            let vp = &faces.view_proj[f];
            if let Some(closed_pipeline) = &self.p.depth_closed {
                let closed = ctx.scene.closed_objects();
                pass.set_pipeline(closed_pipeline);
                ctx.scene.draw_visible_of(&mut pass, vp, |o| closed[o]);
                pass.set_pipeline(&self.p.depth);
                ctx.scene.draw_visible_of(&mut pass, vp, |o| !closed[o]);
            } else {
                pass.set_pipeline(&self.p.depth);
                ctx.scene.draw_visible(&mut pass, vp);
            }
        }
    }

    /// The filterable maps' light `l`: each face's depths into moments blurred along x, then
    /// along y (`moments`).
    fn record_moments(&self, enc: &mut wgpu::CommandEncoder, l: usize) {
        let m = &self.maps[self.map_of[l]];
        let (Some(mp), Some(mt)) = (&self.p.moments, &m.moments) else {
            return;
        };
        for f in 0..mt.views.len() {
            let offsets = [
                self.lights.offset(l),
                self.face_slots.offset(Self::face_slot(l, f)),
            ];
            let mut h = colour_pass(enc, "moments, blurred along x", &mt.spare_views[f], None);
            h.set_pipeline(&mp.horizontal);
            h.set_bind_group(2, &self.light_bg, &offsets);
            h.set_bind_group(3, &m.bind_group, &[]);
            h.draw(0..3, 0..1);
            drop(h);
            let mut v = colour_pass(enc, "moments, blurred along y", &mt.views[f], None);
            v.set_pipeline(&mp.vertical);
            v.set_bind_group(1, &mt.blur_bind_group, &[]);
            v.set_bind_group(2, &self.light_bg, &offsets);
            v.draw(0..3, 0..1);
        }
    }

    /// Light `l`'s visibility pass from its map into its layer: written, or added.
    fn record_vis(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, l: usize, add: bool) {
        // Denoising, the pass renders into the spare and the blur writes the layer.
        let spare = self
            .denoise
            .as_ref()
            .filter(|_| !add)
            .and_then(|d| d.spare());
        let mut pass = colour_pass(
            enc,
            "shadow visibility",
            spare.unwrap_or_else(|| ctx.layer(l)),
            None,
        );
        pass.set_pipeline(if add {
            &self.p.visibility_add
        } else {
            &self.p.visibility
        });
        pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
        pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
        let offsets = [
            self.lights.offset(l),
            self.face_slots.offset(Self::face_slot(l, 0)),
        ];
        pass.set_bind_group(2, &self.light_bg, &offsets);
        pass.set_bind_group(3, &self.maps[self.map_of[l]].bind_group, &[]);
        pass.draw(0..3, 0..1);
        drop(pass);
        if let (Some(d), Some(_)) = (&self.denoise, spare) {
            d.record(ctx, enc, l);
        }
    }
}

fn light_bind_group(
    gpu: &Gpu,
    p: &Pipelines,
    lights: &UniformRing<ShadowLightGpu>,
    faces: &UniformRing<DepthFaceGpu>,
) -> wgpu::BindGroup {
    gpu.bind_group(
        "shadow light",
        &p.light_layout,
        &[lights.binding(), faces.binding()],
    )
}

impl Technique for MapTechnique {
    /// In place unless the pipeline state changed: the biases and the filter's settings are
    /// uniforms, `map_size` makes the maps again in the next `prepare`; the frame after is
    /// that of a new instance (temporal state, the sample-fitted cascades', is cleared).
    fn update(&mut self, _gpu: &Gpu, params: &Params) -> Result<Change, RenderError> {
        let member = (self.make)(params)?;
        if PipelineKey::of(&member) != self.key {
            return Ok(Change::Rebuild);
        }
        let change = if member.map.map_size != self.map.map_size {
            Change::Maps
        } else {
            Change::Uniforms
        };
        self.map = member.map;
        self.soft = member.scored_against == crate::technique::Reference::Area;
        self.filter = member.filter;
        self.projection = member.projection;
        self.tint = match member.debug {
            MapDebug::Tint(t) => t,
            _ => 0.0,
        };
        self.sample_fits.clear();
        Ok(change)
    }

    fn wants_surface_points(&self) -> bool {
        matches!(self.projection, Projection::Cascaded(c) if c.to_samples)
    }

    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        let lights = ctx.lights;
        self.sample_fits.resize(lights.len(), None);
        // Accumulating, the lights of one layer draw one after the other through one map.
        self.accumulating = ctx.accumulate;
        self.map_of = (0..lights.len())
            .map(|l| match (ctx.accumulate, ctx.light_layers) {
                (true, Some(m)) => m[l] as usize,
                _ => l,
            })
            .collect();
        let n_maps = self.map_of.iter().map(|&m| m + 1).max().unwrap_or(0);
        self.maps.truncate(n_maps);
        self.map_generation.truncate(n_maps);
        let mut uniforms = Vec::with_capacity(lights.len());
        let mut slots = Vec::with_capacity(lights.len() * MAX_FACES);
        self.faces.clear();
        for (l, light) in lights.iter().enumerate() {
            let faces = self.light_faces(l, light, ctx);
            uniforms.push(self.uniform(light, &faces, ctx));
            slots.extend((0..MAX_FACES as u32).map(|f| DepthFaceGpu {
                index: [f, 0, 0, 0],
            }));
            let shape = MapShape {
                size: self.map.map_size,
                faces: faces.view_proj.len() as u32,
                access: self.access,
            };
            self.ensure_map(gpu, self.map_of[l], shape);
            self.faces.push(Faces {
                view_proj: faces.view_proj,
                perspective: faces.perspective,
                near: faces.near,
                far: faces.far,
            });
        }
        if let Some(d) = &mut self.denoise {
            let diagonal = ctx.scene.bounds_ws.extent().length();
            d.ensure(gpu, (ctx.view.width, ctx.view.height), diagonal);
        }
        let grew_lights = self.lights.write(gpu, &uniforms);
        let grew_faces = self.face_slots.write(gpu, &slots);
        if grew_lights || grew_faces {
            self.light_bg = light_bind_group(gpu, &self.p, &self.lights, &self.face_slots);
        }
        if let (Some(d), Some(m), Some(f)) =
            (&mut self.debug, self.maps.first(), self.faces.first())
        {
            let size = (ctx.view.width, ctx.view.height);
            d.prepare(
                gpu,
                m,
                self.map_generation[0],
                size,
                (f.perspective, f.near, f.far),
            );
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let n = self.faces.len();
        if self.accumulating {
            // One map per layer, reused light after light: depth, then its visibility added.
            let s = ctx
                .profiler
                .begin(enc, format!("{n} lights: depth + visibility (added)"));
            for l in 0..n {
                self.record_depth(ctx, enc, l);
                self.record_moments(enc, l);
                self.record_vis(ctx, enc, l, true);
            }
            ctx.profiler.end(enc, s);
            return;
        }
        for l in 0..n {
            let s = ctx.profiler.begin(enc, format!("light {l}: depth"));
            self.record_depth(ctx, enc, l);
            ctx.profiler.end(enc, s);
            if self.p.moments.is_some() {
                let s = ctx
                    .profiler
                    .begin(enc, format!("light {l}: moments + blur"));
                self.record_moments(enc, l);
                ctx.profiler.end(enc, s);
            }
        }
        self.record_visibility(ctx, enc);
    }

    fn accumulates(&self) -> bool {
        true
    }

    fn shares_maps(&self) -> bool {
        true
    }

    fn record_visibility(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        for l in 0..self.faces.len() {
            let s = ctx.profiler.begin(enc, format!("light {l}: visibility"));
            self.record_vis(ctx, enc, l, false);
            ctx.profiler.end(enc, s);
        }
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        if let Some(d) = &self.debug
            && !self.maps.is_empty()
        {
            d.draw(enc, color, (ctx.view.width, ctx.view.height));
        }
        if self.moments_debug
            && let (Some(mp), Some(&map)) = (&self.p.moments, self.map_of.first())
        {
            let size = (ctx.view.width, ctx.view.height);
            let offsets = [
                self.lights.offset(0),
                self.face_slots.offset(Self::face_slot(0, 0)),
            ];
            let mut pass = colour_pass(enc, "moments debug view", color, None);
            set_corner_viewport(&mut pass, corner_rect(size, 1, 1), size);
            pass.set_pipeline(&mp.debug);
            pass.set_bind_group(2, &self.light_bg, &offsets);
            pass.set_bind_group(3, &self.maps[map].bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}
