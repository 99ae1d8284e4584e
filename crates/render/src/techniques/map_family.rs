//! What `shadow-map`, `pcf` and `pcss` share (TECHNIQUES.md §2, §5): one square depth map per
//! light through a frustum fitted to the scene (`light_space`), the depth pass with its cull
//! mode and rasteriser slope bias, and a full-screen visibility pass per light whose filter is
//! the technique's own WGSL (`filter_visibility` in `shaders/shadow_map/<name>.wgsl`).
//!
//! Biases, all of them zeroable to show their artifact on purpose:
//! * `bias`: constant, world units along the light's view axis (the comparison depth is moved
//!   that far towards the light, through the same projection as the map);
//! * `slope_bias`: texels × tan θ (θ between normal and light), in the shader;
//! * `raster_slope_bias`: the depth pass's own slope-scaled depth bias (pipeline state, units
//!   of the rasteriser's maximum depth slope);
//! * `normal_offset`: the lookup moves this many texels along the surface normal, × sin θ.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};
use penumbra_scene::{Aabb, Light, LightKind};
use wgpu::util::DeviceExt;

use crate::RenderError;
use crate::gpu::Gpu;
use crate::light_space::{LightFrustum, fit_light_frustum};
use crate::params::{ParamKind, ParamSpec, Params};
use crate::renderer::{colour_pass, texture_entry};
use crate::scene_gpu::VERTEX_LAYOUT;
use crate::technique::{FrameContext, FrameLayouts, Technique, VISIBILITY_FORMAT};

pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The parameters every member of the family has.
pub const COMMON_PARAMS: [ParamSpec; 7] = [
    ParamSpec {
        name: "map_size",
        kind: ParamKind::Int {
            min: 16,
            max: 16384,
        },
        default: "2048",
        help: "shadow map width and height in texels",
    },
    ParamSpec {
        name: "bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0.02",
        help: "constant depth bias, world units along the light's view axis (0 shows acne; large values peter-panning)",
    },
    ParamSpec {
        name: "slope_bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "1",
        help: "slope-scaled bias in the shader: texels x tan(angle between normal and light)",
    },
    ParamSpec {
        name: "raster_slope_bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0",
        help: "slope-scaled depth bias of the depth pass (pipeline depth-bias state)",
    },
    ParamSpec {
        name: "normal_offset",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0.5",
        help: "move the lookup this many texels along the surface normal (x sin of the angle to the light)",
    },
    ParamSpec {
        name: "cull",
        kind: ParamKind::Choice(&["none", "back", "front"]),
        default: "none",
        help: "faces culled in the depth pass; front stores back faces (fails on single-sided geometry: an open plane, the bunny's holes)",
    },
    ParamSpec {
        name: "debug",
        kind: ParamKind::Choice(&["none", "shadow-map"]),
        default: "none",
        help: "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image",
    },
];

/// Matches `ShadowLight` in `shaders/shadow_map/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ShadowLightGpu {
    pub view_proj: [Mat4; MAX_FACES],
    pub params: Vec4,
    pub texel: Vec4,
    pub kernel: Vec4,
    pub light_ws: Vec4,
    pub faces: Vec4,
    pub splits: [Vec4; 2],
    pub cascade_texel: [Vec4; 2],
    pub camera_ws: Vec4,
    pub camera_fwd: Vec4,
}

/// Layers a light's map may have (`MAX_FACES` in `common.wgsl`): 6 cube faces or 8 cascades.
pub const MAX_FACES: usize = 8;

/// How the shader picks a layer (`MODE_*` in `common.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceMode {
    Single = 0,
    Cube = 1,
    Cascades = 2,
}

/// The module of a family member: the shared parts, then its own filter.
pub fn source(own: &str) -> String {
    crate::shaders::fullscreen(&crate::shaders::compose(&[
        include_str!("../shaders/shadow_map/common.wgsl"),
        own,
    ]))
}

/// World size of one texel at unit distance (perspective) or anywhere (orthographic).
pub fn texel_world_unit(f: &LightFrustum, map_size: u32) -> f32 {
    // proj.x_axis.x is 1 / tan(half fov) for a perspective frustum (so 2 / it is the map's
    // width at unit distance) and 2 / width for an orthographic one: 2 / it is the width.
    2.0 / f.proj.x_axis.x / map_size as f32
}

struct LightMap {
    /// Group 2 per face: the light's uniform and the face index (the depth pass's).
    face_bgs: Vec<wgpu::BindGroup>,
    face_view_proj: Vec<Mat4>,
    /// One render view per face (a layer of the map array).
    depth_views: Vec<wgpu::TextureView>,
    /// The map's depths as f32 bits (R32Uint), for techniques that read depths themselves.
    bits_views: Option<Vec<wgpu::TextureView>>,
    /// All layers of the depth bits, for the debug view.
    bits_array: Option<wgpu::TextureView>,
    map_bg: wgpu::BindGroup,
    /// (layers, perspective, near, far), for the debug view.
    info: (u32, bool, f32, f32),
}

/// Format of the depth-bits copy (see `shaders/shadow_map/pcss.wgsl`).
pub const DEPTH_BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// How a family member samples its map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapAccess {
    /// Nearest-texel comparisons only.
    Compare,
    /// Bilinear comparisons (the hardware 2×2 PCF).
    CompareBilinear,
    /// Comparisons plus the depths themselves (the depth pass also writes R32Uint bits).
    CompareAndDepths,
}

/// Per-technique filter settings for the `filter` slot of `ShadowLight`.
pub type FilterFn = fn(&Params, &Light) -> Vec4;

pub struct MapTechnique {
    params: Params,
    filter: FilterFn,
    light_layout: wgpu::BindGroupLayout,
    map_layout: wgpu::BindGroupLayout,
    depth_pipeline: wgpu::RenderPipeline,
    vis_pipeline: wgpu::RenderPipeline,
    /// One comparison sampler per map (GL cannot pair one texture with two samplers):
    /// nearest, or bilinear for the hardware 2×2 filter.
    cmp: wgpu::Sampler,
    access: MapAccess,
    projection: Projection,
    /// `debug=shadow-map`: the overlay pipeline and its layout.
    debug_view: Option<(wgpu::RenderPipeline, wgpu::BindGroupLayout)>,
    maps: Vec<LightMap>,
    /// Per light: what sample-fitted cascades chose last frame.
    sample_fits: Vec<Option<SampleFit>>,
}

impl MapTechnique {
    pub fn create(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        params: &Params,
        module_src: &str,
        filter: FilterFn,
        access: MapAccess,
        projection: Projection,
    ) -> Result<Box<dyn Technique>, RenderError> {
        let map_size = params.int("map_size");
        gpu.check_texture_size("map_size", map_size, map_size)?;
        let debug_view = (params.0.get("debug").map(|v| v.to_string()).as_deref()
            == Some("shadow-map"))
        .then(|| debug_pipeline(gpu));
        // The debug view reads depths too.
        let access = if debug_view.is_some() && access == MapAccess::Compare {
            MapAccess::CompareAndDepths
        } else {
            access
        };
        let device = &gpu.device;
        let uniform = |binding| {
            crate::renderer::uniform_entry(
                binding,
                wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            )
        };
        let light_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow light"),
            entries: &[uniform(0), uniform(1)],
        });
        let cmp_entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
            count: None,
        };
        let d2a = wgpu::TextureViewDimension::D2Array;
        let mut entries = vec![
            texture_entry(0, wgpu::TextureSampleType::Depth, d2a),
            cmp_entry(1),
        ];
        if access == MapAccess::CompareAndDepths {
            entries.push(texture_entry(2, wgpu::TextureSampleType::Uint, d2a));
        }
        let map_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow map"),
            entries: &entries,
        });
        let module = gpu.shader("shadow map family", module_src);

        let depth_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow depth"),
            bind_group_layouts: &[None, None, Some(&light_layout)],
            immediate_size: 0,
        });
        let cull_mode = match params.choice("cull") {
            "back" => Some(wgpu::Face::Back),
            "front" => Some(wgpu::Face::Front),
            _ => None,
        };
        let depth_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow depth"),
            layout: Some(&depth_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_depth"),
                compilation_options: Default::default(),
                buffers: &[Some(VERTEX_LAYOUT)],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: wgpu::DepthBiasState {
                    constant: 0,
                    slope_scale: params.float("raster_slope_bias"),
                    clamp: 0.0,
                },
            }),
            multisample: Default::default(),
            fragment: (access == MapAccess::CompareAndDepths).then(|| wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_depth_bits"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: DEPTH_BITS_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let vis_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow visibility"),
            bind_group_layouts: &[
                None,
                Some(&layouts.gbuffer),
                Some(&light_layout),
                Some(&map_layout),
            ],
            immediate_size: 0,
        });
        let vis_pipeline = fullscreen_pipeline(gpu, &module, "fs_visibility", &vis_layout);
        let mode = if access == MapAccess::CompareBilinear {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        let cmp = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: mode,
            min_filter: mode,
            ..Default::default()
        });
        Ok(Box::new(MapTechnique {
            params: params.clone(),
            filter,
            light_layout,
            map_layout,
            depth_pipeline,
            vis_pipeline,
            cmp,
            access,
            projection,
            debug_view,
            maps: Vec::new(),
            sample_fits: Vec::new(),
        }))
    }
}

/// A full-screen pipeline writing one visibility layer.
pub fn fullscreen_pipeline(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    fs: &str,
    layout: &wgpu::PipelineLayout,
) -> wgpu::RenderPipeline {
    gpu.device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(fs),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_fullscreen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: VISIBILITY_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
}

/// The faces of one light: view-projections, and what the shader needs to invert them.
pub struct LightFaces {
    pub view_proj: Vec<Mat4>,
    pub mode: FaceMode,
    pub perspective: bool,
    pub near: f32,
    pub far: f32,
    /// World size of a texel at unit distance (perspective) or anywhere (orthographic).
    pub texel_unit: f32,
    /// Cascades: far view depth and texel size of each.
    pub splits: Vec<f32>,
    pub cascade_texel: Vec<f32>,
}

/// The six 90° faces around `p`, in the order +x, -x, +y, -y, +z, -z (the order of
/// `cube_face` in `common.wgsl`). Any up vectors do: lookups use these same matrices.
pub fn cube_faces(p: glam::Vec3, bounds: &penumbra_scene::Aabb, map_size: u32) -> LightFaces {
    use glam::Vec3;
    let far = bounds
        .corners()
        .iter()
        .map(|c| c.distance(p))
        .fold(0.0f32, f32::max)
        * 1.01
        + 1e-3;
    let near = (far * 1e-3).max(1e-4);
    let proj = Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, near, far);
    let dirs = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    LightFaces {
        view_proj: dirs
            .iter()
            .map(|(d, up)| proj * Mat4::look_at_rh(p, p + *d, *up))
            .collect(),
        mode: FaceMode::Cube,
        perspective: true,
        near,
        far,
        // 90°: the face spans 2 units at unit distance
        texel_unit: 2.0 / map_size as f32,
        splits: Vec::new(),
        cascade_texel: Vec::new(),
    }
}

/// How a family member places its maps around a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// One frustum fitted to the scene (`light_space::fit_light_frustum`).
    Fitted,
    /// Six cube faces for point and spot lights; the fitted orthographic map for a sun.
    Cube,
    /// Cascades over the camera's view depth for a sun (`light_space::fit_cascade`); the
    /// fitted frustum for point and spot lights.
    Cascaded {
        count: u32,
        lambda: f32,
        stabilize: bool,
        /// Fit each cascade to the part of its slice inside the scene.
        to_scene: bool,
        /// Fit the splits and each cascade to the surface points the camera sees (SDSM).
        to_samples: bool,
        blend: f32,
    },
}

/// What sample-fitted cascades kept from the last frame (for hysteresis).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleFit {
    pub near: f32,
    pub far: f32,
    pub rects: Vec<[f32; 4]>,
}

/// Cascades fitted to the surface points the camera sees (sample distribution shadow maps):
/// the splits span the points' own depth range (not the camera's near and far planes), and
/// each cascade covers the light-space bounds of the points in its slice, those of the previous
/// cascade's cross-fade zone included. `stabilize` rounds the depth range and each rectangle
/// (grown by 5 %) outwards in 1/16 steps and keeps last frame's (`prev`) while it still covers
/// what is needed without being more than 1.25× (depth range) or 1.5× (area) too large: small
/// camera moves change nothing, so nothing shimmers.
#[allow(clippy::too_many_arguments)]
pub fn sample_cascades(
    light: &Light,
    ctx: &FrameContext,
    points: &[Vec3],
    count: u32,
    lambda: f32,
    stabilize: bool,
    blend: f32,
    map_size: u32,
    prev: Option<&SampleFit>,
) -> (LightFaces, SampleFit) {
    use crate::light_space::{
        cascade_from_rect, cascade_splits, fit_cascade, points_bounds_ls, quantize_down,
        quantize_up, stable_rectangle,
    };
    let cam = ctx.shadow_camera;
    let bounds = &ctx.scene.bounds_ws;
    let fwd = (cam.target_ws - cam.position_ws).normalize_or(Vec3::NEG_Z);
    let depth = |p: &Vec3| (*p - cam.position_ws).dot(fwd);
    let (cam_near, cam_far) = cam.clip_planes(bounds);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for p in points {
        let z = depth(p);
        lo = lo.min(z);
        hi = hi.max(z);
    }
    let near_raw = lo.max(cam_near);
    let far_raw = hi.min(cam_far).max(near_raw * 1.01);
    let prev = prev.filter(|_| stabilize);
    let (near, far) = match prev {
        Some(p)
            if p.near <= near_raw
                && p.far >= far_raw
                && p.far - p.near <= 1.25 * (far_raw - near_raw) =>
        {
            (p.near, p.far)
        }
        _ if stabilize => (quantize_down(near_raw).max(cam_near), quantize_up(far_raw)),
        _ => (near_raw, far_raw),
    };
    // Last frame's rectangles are only worth keeping over the same splits.
    let prev_rects = prev
        .filter(|p| (p.near, p.far) == (near, far))
        .map(|p| &p.rects);
    let splits = cascade_splits(near, far, count, lambda);
    let mut rects = Vec::new();
    let cascades: Vec<_> = splits
        .iter()
        .enumerate()
        .map(|(i, &z1)| {
            let z0 = if i == 0 { near } else { splits[i - 1] };
            // The previous cascade fades into this one over its last `blend` of depth.
            let zprev = if i <= 1 { near } else { splits[i - 2] };
            let from = if i == 0 {
                f32::NEG_INFINITY
            } else {
                z0 - blend * (z0 - zprev)
            };
            let to = if i + 1 == splits.len() {
                f32::INFINITY
            } else {
                z1
            };
            let slice: Vec<Vec3> = points
                .iter()
                .copied()
                .filter(|p| (from..=to).contains(&depth(p)))
                .collect();
            if slice.is_empty() {
                let aspect = ctx.view.width as f32 / ctx.view.height as f32;
                let c = fit_cascade(
                    light.direction_ws,
                    cam,
                    aspect,
                    z0,
                    z1,
                    bounds,
                    map_size,
                    stabilize,
                    true,
                );
                rects.push(c.extent);
                return c;
            }
            let need = points_bounds_ls(light.direction_ws, &slice, bounds, map_size, 4.0);
            let area = |r: &[f32; 4]| (r[1] - r[0]) * (r[3] - r[2]);
            // Stabilised: 5 % of headroom, so that a rectangle outlives small camera moves
            // (unstabilised cascades are refitted every frame and need none).
            let slack = if stabilize { 0.05 } else { 0.0 };
            let grown = Aabb {
                min: need.min - need.extent() * slack * 0.5,
                max: need.max + need.extent() * slack * 0.5,
            };
            let fresh = || {
                if stabilize {
                    stable_rectangle(&grown, map_size)
                } else {
                    [need.min.x, need.max.x, need.min.y, need.max.y]
                }
            };
            let rect = match prev_rects.and_then(|r| r.get(i)) {
                Some(r)
                    if r[0] <= need.min.x
                        && r[1] >= need.max.x
                        && r[2] <= need.min.y
                        && r[3] >= need.max.y
                        && area(r) <= 1.5 * area(&stable_rectangle(&grown, map_size)) =>
                {
                    *r
                }
                _ => fresh(),
            };
            rects.push(rect);
            cascade_from_rect(light.direction_ws, rect, bounds, map_size)
        })
        .collect();
    (
        cascade_faces(&cascades, splits),
        SampleFit { near, far, rects },
    )
}

/// The faces of a light drawn as cascades over view depths ending at `splits`.
fn cascade_faces(cascades: &[crate::light_space::Cascade], splits: Vec<f32>) -> LightFaces {
    LightFaces {
        view_proj: cascades.iter().map(|c| c.view_proj).collect(),
        mode: FaceMode::Cascades,
        perspective: false,
        near: cascades[0].near,
        far: cascades[0].far,
        texel_unit: cascades[0].texel,
        cascade_texel: cascades.iter().map(|c| c.texel).collect(),
        splits,
    }
}

impl Projection {
    pub fn faces(self, light: &Light, ctx: &FrameContext, map_size: u32) -> LightFaces {
        let bounds = &ctx.scene.bounds_ws;
        match self {
            Projection::Cube if light.kind != LightKind::Directional => {
                return cube_faces(light.position_ws, bounds, map_size);
            }
            Projection::Cascaded {
                count,
                lambda,
                stabilize,
                to_scene,
                ..
            } if light.kind == LightKind::Directional => {
                let cam = ctx.shadow_camera;
                let (near, far) = cam.clip_planes(bounds);
                // The clip planes are fitted to the scene from where the camera stands: they
                // move with it. Stable cascades need stable splits: round them up to 1/16 of
                // their power of two.
                let (near, far) = if stabilize {
                    (
                        crate::light_space::quantize_up(near),
                        crate::light_space::quantize_up(far),
                    )
                } else {
                    (near, far)
                };
                let aspect = ctx.view.width as f32 / ctx.view.height as f32;
                let splits = crate::light_space::cascade_splits(near, far, count, lambda);
                let cascades: Vec<_> = splits
                    .iter()
                    .enumerate()
                    .map(|(i, &z1)| {
                        let z0 = if i == 0 { near } else { splits[i - 1] };
                        crate::light_space::fit_cascade(
                            light.direction_ws,
                            cam,
                            aspect,
                            z0,
                            z1,
                            bounds,
                            map_size,
                            stabilize,
                            to_scene,
                        )
                    })
                    .collect();
                return cascade_faces(&cascades, splits);
            }
            _ => {}
        }
        let f = fit_light_frustum(light, bounds);
        LightFaces {
            view_proj: vec![f.view_proj()],
            mode: FaceMode::Single,
            perspective: f.perspective,
            near: f.near,
            far: f.far,
            texel_unit: texel_world_unit(&f, map_size),
            splits: Vec::new(),
            cascade_texel: Vec::new(),
        }
    }

    fn blend(self) -> f32 {
        match self {
            Projection::Cascaded { blend, .. } => blend,
            _ => 0.0,
        }
    }
}

fn pack8(v: &[f32]) -> [Vec4; 2] {
    let mut a = [0.0f32; 8];
    for (d, s) in a.iter_mut().zip(v) {
        *d = *s;
    }
    [Vec4::from_slice(&a[..4]), Vec4::from_slice(&a[4..])]
}

impl Technique for MapTechnique {
    fn wants_surface_points(&self) -> bool {
        matches!(
            self.projection,
            Projection::Cascaded {
                to_samples: true,
                ..
            }
        )
    }
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let device = &ctx.gpu.device;
        let p = &self.params;
        let map_size = p.int("map_size");
        self.maps.clear();
        self.sample_fits.resize(ctx.scene.scene.lights.len(), None);
        for (l, light) in ctx.scene.scene.lights.iter().enumerate() {
            let faces = match (self.projection, ctx.surface_points) {
                (
                    Projection::Cascaded {
                        count,
                        lambda,
                        stabilize,
                        to_samples: true,
                        blend,
                        ..
                    },
                    Some(points),
                ) if light.kind == LightKind::Directional && !points.is_empty() => {
                    let (faces, fit) = sample_cascades(
                        light,
                        ctx,
                        points,
                        count,
                        lambda,
                        stabilize,
                        blend,
                        map_size,
                        self.sample_fits[l].as_ref(),
                    );
                    self.sample_fits[l] = Some(fit);
                    faces
                }
                _ => self.projection.faces(light, ctx, map_size),
            };
            let n_faces = faces.view_proj.len() as u32;
            let cam = ctx.shadow_camera;
            let mut view_proj = [Mat4::IDENTITY; MAX_FACES];
            view_proj[..faces.view_proj.len()].copy_from_slice(&faces.view_proj);
            let u = ShadowLightGpu {
                view_proj,
                params: Vec4::new(
                    if faces.perspective { 1.0 } else { 0.0 },
                    faces.near,
                    faces.far,
                    p.float("bias"),
                ),
                texel: Vec4::new(
                    map_size as f32,
                    p.float("slope_bias"),
                    p.float("normal_offset"),
                    faces.texel_unit,
                ),
                kernel: (self.filter)(p, light),
                light_ws: match light.kind {
                    LightKind::Directional => light.direction_ws.extend(0.0),
                    _ => light.position_ws.extend(1.0),
                },
                faces: Vec4::new(
                    n_faces as f32,
                    faces.mode as u32 as f32,
                    self.projection.blend(),
                    // The debug tint of the layers (cascaded's debug=cascades).
                    if p.0
                        .get("debug")
                        .is_some_and(|v| v.to_string() == "cascades")
                    {
                        1.0
                    } else {
                        0.0
                    },
                ),
                splits: pack8(&faces.splits),
                cascade_texel: pack8(&faces.cascade_texel),
                camera_ws: cam.position_ws.extend(1.0),
                camera_fwd: (cam.target_ws - cam.position_ws)
                    .normalize_or(glam::Vec3::NEG_Z)
                    .extend(0.0),
            };
            let ubo = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("shadow light"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let face_bgs: Vec<wgpu::BindGroup> = (0..n_faces)
                .map(|f| {
                    let face = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("depth face"),
                        contents: bytemuck::bytes_of(&[f, 0u32, 0, 0]),
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("shadow light face"),
                        layout: &self.light_layout,
                        entries: &[
                            wgpu::BindGroupEntry {
                                binding: 0,
                                resource: ubo.as_entire_binding(),
                            },
                            wgpu::BindGroupEntry {
                                binding: 1,
                                resource: face.as_entire_binding(),
                            },
                        ],
                    })
                })
                .collect();
            // One spare layer: wgpu's GL backend takes a 1-layer array texture for a plain 2-D
            // texture and a 6-layer one for a cube map, and neither binds as a 2-D array.
            let layers = n_faces + 1;
            let map_desc = wgpu::TextureDescriptor {
                label: Some("shadow map"),
                size: wgpu::Extent3d {
                    width: map_size,
                    height: map_size,
                    depth_or_array_layers: layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            };
            let layer_views = |t: &wgpu::Texture| -> Vec<wgpu::TextureView> {
                (0..n_faces)
                    .map(|l| {
                        t.create_view(&wgpu::TextureViewDescriptor {
                            dimension: Some(wgpu::TextureViewDimension::D2),
                            base_array_layer: l,
                            array_layer_count: Some(1),
                            ..Default::default()
                        })
                    })
                    .collect()
            };
            let array_view = |t: &wgpu::Texture| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..Default::default()
                })
            };
            let map = device.create_texture(&map_desc);
            let bits = (self.access == MapAccess::CompareAndDepths).then(|| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("shadow map depth bits"),
                    format: DEPTH_BITS_FORMAT,
                    ..map_desc
                })
            });
            let map_array = array_view(&map);
            let bits_array = bits.as_ref().map(array_view);
            let bits_binding = bits.as_ref().map(array_view);
            let mut entries = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&map_array),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.cmp),
                },
            ];
            if let Some(v) = &bits_binding {
                entries.push(wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(v),
                });
            }
            let map_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow map"),
                layout: &self.map_layout,
                entries: &entries,
            });
            self.maps.push(LightMap {
                face_bgs,
                depth_views: layer_views(&map),
                bits_views: bits.as_ref().map(layer_views),
                bits_array,
                map_bg,
                info: (n_faces, faces.perspective, faces.near, faces.far),
                face_view_proj: faces.view_proj,
            });
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        for (i, m) in self.maps.iter().enumerate() {
            for (f, depth_view) in m.depth_views.iter().enumerate() {
                // Far depth, as f32 bits, where nothing was drawn.
                let far_bits = wgpu::Color {
                    r: 1.0f32.to_bits() as f64,
                    g: 0.0,
                    b: 0.0,
                    a: 0.0,
                };
                let bits = m
                    .bits_views
                    .as_ref()
                    .map(|v| wgpu::RenderPassColorAttachment {
                        view: &v[f],
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(far_bits),
                            store: wgpu::StoreOp::Store,
                        },
                    });
                let colour: &[Option<wgpu::RenderPassColorAttachment>] = if bits.is_some() {
                    std::slice::from_ref(&bits)
                } else {
                    &[]
                };
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow depth"),
                    color_attachments: colour,
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.depth_pipeline);
                pass.set_bind_group(2, &m.face_bgs[f], &[]);
                // Per-face culling: a cube face draws only the objects in its frustum.
                ctx.scene.draw_visible(&mut pass, &m.face_view_proj[f]);
            }
            let mut pass = colour_pass(enc, "shadow visibility", &ctx.visibility_layers[i], None);
            pass.set_pipeline(&self.vis_pipeline);
            pass.set_bind_group(1, ctx.gbuffer_bind_group, &[]);
            pass.set_bind_group(2, &m.face_bgs[0], &[]);
            pass.set_bind_group(3, &m.map_bg, &[]);
            pass.draw(0..3, 0..1);
        }
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        let (Some((pipeline, layout)), Some(m)) = (&self.debug_view, self.maps.first()) else {
            return;
        };
        let Some(bits) = &m.bits_array else { return };
        let (layers, perspective, near, far) = m.info;
        let cols = match layers {
            1 => 1,
            2..=6 => 3,
            _ => 4,
        };
        let rows = layers.div_ceil(cols);
        let (w, h) = (ctx.view.width as f32, ctx.view.height as f32);
        let tile = (h / 3.0).min((w - 16.0) / cols as f32).max(1.0).floor();
        let rect = [
            8.0,
            (h - 8.0 - rows as f32 * tile).max(0.0),
            cols as f32 * tile,
            rows as f32 * tile,
        ];
        let u: [f32; 12] = [
            rect[0],
            rect[1],
            rect[2],
            rect[3],
            cols as f32,
            layers as f32,
            if perspective { 1.0 } else { 0.0 },
            0.0,
            near,
            far,
            0.0,
            0.0,
        ];
        let device = &ctx.gpu.device;
        let ubo = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("debug view"),
            contents: bytemuck::cast_slice(&u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("debug view"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ubo.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(bits),
                },
            ],
        });
        let mut pass = colour_pass(enc, "debug view", color, None);
        pass.set_viewport(
            rect[0],
            rect[1],
            rect[2].min(w - rect[0]),
            rect[3].min(h - rect[1]),
            0.0,
            1.0,
        );
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The overlay of `debug=shadow-map` (`shaders/shadow_map/debug.wgsl`).
fn debug_pipeline(gpu: &Gpu) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let device = &gpu.device;
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("debug view"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            texture_entry(
                1,
                wgpu::TextureSampleType::Uint,
                wgpu::TextureViewDimension::D2Array,
            ),
        ],
    });
    let module = gpu.shader("shadow map debug view", DEBUG_WGSL);
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("debug view"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("debug view"),
        layout: Some(&pl),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_debug"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_debug"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: crate::renderer::COLOR_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout)
}

/// The debug view's own module (it shares nothing with the family's).
pub const DEBUG_WGSL: &str = include_str!("../shaders/shadow_map/debug.wgsl");
