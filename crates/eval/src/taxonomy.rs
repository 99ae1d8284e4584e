//! The lecture's vocabulary, per pixel: for one light, what each surface pixel of a frame is,
//! by what the ray-traced truth says: lit, in attached shadow (facing away), in a cast shadow
//! (another object hides the light), in a self-shadow (the receiver hides it from itself), in
//! the inner penumbra (partly lit, the light's centre hidden) or the outer one (partly lit,
//! the centre visible), or no surface at all.
//!
//! Two steps, so that the same zones can be drawn for any visibility:
//! 1. [`ZoneGeometry`], once per frame from the truth's geometry: per pixel and light, whether
//!    the surface faces the light (its shading normal, the scoring rule, and its facet: the
//!    terminator band between them) and, where both do, which object the ray toward the
//!    light's centre hits first (the hard reference's ray, from the same geometric origin);
//! 2. [`classify`], per visibility: the area reference's values give the truth's zones, a
//!    technique's visibility layer gives the zones that technique models (the same geometry,
//!    its own idea of how much light arrives).
//!
//! [`agreement`] compares two classifications zone by zone; [`zone_image`] draws one with
//! [`Zone::color`] (and [`Zone::label`] for a legend).

use glam::Vec3;
use penumbra_metrics::score::facing_mask;
use penumbra_reference::lights::hard_ray;
use penumbra_reference::{Surfaces, Tracer, in_terminator_band};
use penumbra_render::renderer::NO_OBJECT;
use penumbra_scene::Scene;
use rayon::prelude::*;

use crate::session::Session;

/// Visibility within this of 0 is umbra and within this of 1 is lit. The area reference's
/// values are multiples of 1 / samples (1/64 ≈ 0.016 at the default 64 samples, 1/1024 at the
/// most anyone traces), so 1e-3 separates "no sample lit" from "one sample lit". A technique's
/// layer is f32 from filtered maps, so its exact 0 and 1 may come back as 1e-6 off; 1e-3 is
/// also below an 8-bit layer's step (1/255 ≈ 0.004), so one step of light is already penumbra.
pub const VISIBILITY_TOLERANCE: f32 = 1e-3;

/// What one pixel is, for one light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Zone {
    /// Background: no surface drawn.
    NoSurface,
    /// Fully visible (v ≈ 1).
    Lit,
    /// The surface faces away from the light (N·L ≤ 0): dark whatever lies between.
    Attached,
    /// The terminator band: the shading normal faces the light, the facet drawn there does
    /// not ([`Exposure::TurnedAway`]): the facet's own shadow, scored like every pixel.
    Terminator,
    /// Umbra (v ≈ 0) whose blocker, the first hit toward the light's centre, is another object.
    CastShadow,
    /// Umbra whose blocker is the receiver itself.
    SelfShadow,
    /// Partly visible, the light's centre hidden (inside the point light's shadow).
    InnerPenumbra,
    /// Partly visible, the light's centre visible (outside the point light's shadow).
    OuterPenumbra,
}

impl Zone {
    /// How many zones there are: the length of [`Zone::ALL`] and of [`ZoneCounts`].
    pub const COUNT: usize = 8;
    /// Every zone, in the order of [`Zone::index`] (legends and tables list them so).
    pub const ALL: [Zone; Zone::COUNT] = [
        Zone::NoSurface,
        Zone::Lit,
        Zone::Attached,
        Zone::Terminator,
        Zone::CastShadow,
        Zone::SelfShadow,
        Zone::InnerPenumbra,
        Zone::OuterPenumbra,
    ];

    /// Its place in [`Zone::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short words for a legend.
    pub fn label(self) -> &'static str {
        match self {
            Zone::NoSurface => "no surface",
            Zone::Lit => "lit",
            Zone::Attached => "attached shadow",
            Zone::Terminator => "terminator band",
            Zone::CastShadow => "cast shadow",
            Zone::SelfShadow => "self-shadow",
            Zone::InnerPenumbra => "inner penumbra",
            Zone::OuterPenumbra => "outer penumbra",
        }
    }

    /// An opaque sRGB colour for overlays and legends: the Okabe–Ito palette, whose colours
    /// stay apart under the common colour-vision deficiencies. Lit is the light yellow, the
    /// outer penumbra the orange next to it, the umbrae the dark blue and green, the inner
    /// penumbra the sky blue between, attached shadow the reddish purple and the terminator
    /// band beside it the vermillion; background is black.
    pub fn color(self) -> [u8; 4] {
        match self {
            Zone::NoSurface => [0, 0, 0, 255],
            Zone::Lit => [240, 228, 66, 255],
            Zone::Attached => [204, 121, 167, 255],
            Zone::Terminator => [213, 94, 0, 255],
            Zone::CastShadow => [0, 114, 178, 255],
            Zone::SelfShadow => [0, 158, 115, 255],
            Zone::InnerPenumbra => [86, 180, 233, 255],
            Zone::OuterPenumbra => [230, 159, 0, 255],
        }
    }

    /// Inner or outer penumbra: partly visible.
    pub fn is_penumbra(self) -> bool {
        matches!(self, Zone::InnerPenumbra | Zone::OuterPenumbra)
    }

    /// Cast or self-shadow.
    pub fn is_umbra(self) -> bool {
        matches!(self, Zone::CastShadow | Zone::SelfShadow)
    }
}

/// What the truth's geometry says about one pixel and one light, whatever the visibility.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exposure {
    /// Background: no surface drawn at the pixel.
    NoSurface,
    /// N·L ≤ 0: the rule of [`facing_mask`] (the pixels a technique is not scored on).
    FacingAway,
    /// The terminator band: N·L > 0 by the interpolated (shading) normal, but the facet drawn
    /// at the pixel is turned away from the light ([`penumbra_reference::in_terminator_band`],
    /// the one test for it): the tessellated surface itself faces away, just past the smooth
    /// normal's terminator (the "shadow terminator" of a mesh). The truth is the facet's own
    /// shadow there: an attached shadow, not a self-shadow.
    TurnedAway,
    /// N·L > 0; `blocker` is the object the ray toward the light's centre hits first (an index
    /// into `scene.objects`), None where it reaches the centre: the hard reference's answer.
    Facing {
        /// The first object hit toward the light's centre (its index in `scene.objects`);
        /// None: the centre is visible.
        blocker: Option<u32>,
    },
}

/// The per-pixel, per-light precomputation [`classify`] reads.
#[derive(Clone, Debug)]
pub struct ZoneGeometry {
    /// The frame's width in pixels (rows of `receiver` and `exposure` are this long).
    pub width: usize,
    pub(crate) lights: usize,
    /// Per pixel, the object seen there (the G-buffer's id), or [`NO_OBJECT`].
    pub receiver: Vec<u32>,
    /// Pixel-major, `lights` per pixel.
    pub exposure: Vec<Exposure>,
    /// Rays cast to find the blockers.
    pub rays: u64,
}

/// Per triangle of `scene.triangles_ws()` (the order a [`Tracer`] over the scene is built
/// from), the index of its object in `scene.objects`.
pub fn triangle_objects(scene: &Scene) -> Vec<u32> {
    let mut out = Vec::with_capacity(scene.triangle_count());
    for (i, o) in scene.objects.iter().enumerate() {
        out.extend(std::iter::repeat_n(i as u32, o.mesh.triangle_count()));
    }
    out
}

/// What [`ZoneGeometry::new`] traces against: the tracer and each triangle's object.
struct Truth<'a> {
    tracer: &'a Tracer,
    objects: Vec<u32>,
}

impl Truth<'_> {
    /// The exposure of a surface point whose facet faces the light: the centre ray's first
    /// hit, as [`penumbra_reference::lights::hard_from`] casts it (same origin, direction and
    /// length).
    fn facing(
        &self,
        rays: &mut penumbra_reference::Rays,
        light: &penumbra_scene::Light,
        (p, n): (Vec3, Vec3),
    ) -> Exposure {
        let Ok((o, dir, tmax)) = hard_ray(light, p, n, self.tracer.far) else {
            return Exposure::Facing { blocker: None };
        };
        let Some((_, tri)) = rays.closest_hit_triangle(o, dir, tmax) else {
            return Exposure::Facing { blocker: None };
        };
        // A triangle past the scene's (a tracer built from other triangles) blocks as an
        // unknown object: never the receiver.
        let blocker = self.objects.get(tri).copied().unwrap_or(NO_OBJECT);
        Exposure::Facing {
            blocker: Some(blocker),
        }
    }
}

impl ZoneGeometry {
    /// The exposure of every pixel of `surfaces` (the truth's geometric surfaces, whose
    /// objects are `object_id` and whose shading normals are `shading`) to each of `scene`'s
    /// lights, from `tracer` (built from `scene.triangles_ws()`, as a session's is). Rows are
    /// traced in parallel.
    pub fn new(
        tracer: &Tracer,
        scene: &Scene,
        surfaces: Surfaces,
        shading: &[[f32; 3]],
        object_id: &[u32],
    ) -> ZoneGeometry {
        let Surfaces {
            width,
            positions,
            normals,
        } = surfaces;
        let lights = scene.lights.len();
        let px = positions.len().min(normals.len()).min(shading.len());
        let facing: Vec<Vec<bool>> = scene
            .lights
            .iter()
            .map(|l| facing_mask(positions, shading, l))
            .collect();
        let truth = Truth {
            tracer,
            objects: triangle_objects(scene),
        };
        let receiver: Vec<u32> = (0..px)
            .map(|i| object_id.get(i).copied().unwrap_or(NO_OBJECT))
            .collect();
        let mut exposure = vec![Exposure::NoSurface; px * lights];
        let row = (width * lights).max(1);
        let rays = exposure
            .par_chunks_mut(row)
            .enumerate()
            .map(|(y, out)| {
                let mut rays = tracer.rays();
                for (k, e) in out.iter_mut().enumerate() {
                    let (i, l) = (y * width + k / lights, k % lights);
                    let (p, n) = (Vec3::from(positions[i]), Vec3::from(normals[i]));
                    let light = &scene.lights[l];
                    *e = if !(p.is_finite() && n.is_finite()) {
                        Exposure::NoSurface
                    } else if !facing[l][i] {
                        Exposure::FacingAway
                    } else if in_terminator_band(Vec3::from(shading[i]), n, light.dir_to_light(p)) {
                        Exposure::TurnedAway
                    } else {
                        truth.facing(&mut rays, light, (p, n))
                    };
                }
                rays.cast
            })
            .sum();
        ZoneGeometry {
            width,
            lights,
            receiver,
            exposure,
            rays,
        }
    }

    /// The geometry of a session's G-buffer, traced with its BVH.
    pub fn of_session(session: &Session) -> ZoneGeometry {
        ZoneGeometry::new(
            &session.tracer,
            &session.scene,
            session.surfaces(),
            &session.base.normal,
            &session.base.object_id,
        )
    }

    /// Pixels in the frame (width × height).
    pub fn pixels(&self) -> usize {
        self.receiver.len()
    }

    /// Pixel `i`'s exposure to light `l`.
    pub fn at(&self, i: usize, l: usize) -> Exposure {
        self.exposure[i * self.lights + l]
    }
}

/// The zone of a pixel with exposure `e` on object `receiver`, given visibility `v`.
/// A non-finite `v` (no value) reads as 0, unlit.
pub fn zone_of(e: Exposure, receiver: u32, v: f32) -> Zone {
    let v = if v.is_nan() { 0.0 } else { v };
    match e {
        Exposure::NoSurface => Zone::NoSurface,
        Exposure::FacingAway => Zone::Attached,
        Exposure::TurnedAway => Zone::Terminator,
        Exposure::Facing { .. } if v >= 1.0 - VISIBILITY_TOLERANCE => Zone::Lit,
        // Umbra whose centre ray reaches the light (a technique darker than the truth, or the
        // area samples all blocked around an open centre): cast by something, not by the
        // receiver as far as the truth knows.
        Exposure::Facing { blocker } if v <= VISIBILITY_TOLERANCE => match blocker {
            Some(b) if b == receiver && b != NO_OBJECT => Zone::SelfShadow,
            _ => Zone::CastShadow,
        },
        Exposure::Facing { blocker: Some(_) } => Zone::InnerPenumbra,
        Exposure::Facing { blocker: None } => Zone::OuterPenumbra,
    }
}

/// Every pixel's zone for light `light`, with `visibility` pixel-major, `stride` values per
/// pixel (the area reference's values, or a technique's visibility layer: both have one per
/// light). Panics if `light` is not below `stride` and the geometry's light count, or if
/// `visibility` has fewer than `stride` values for each pixel.
pub fn classify(
    geometry: &ZoneGeometry,
    visibility: &[f32],
    stride: usize,
    light: usize,
) -> Vec<Zone> {
    assert!(
        light < stride && light < geometry.lights,
        "light {light} of {} (stride {stride})",
        geometry.lights
    );
    let px = geometry.pixels();
    assert!(
        visibility.len() >= px * stride,
        "{} visibility values for {px} pixels × {stride}",
        visibility.len()
    );
    (0..px)
        .map(|i| {
            zone_of(
                geometry.at(i, light),
                geometry.receiver[i],
                visibility[i * stride + light],
            )
        })
        .collect()
}

/// The truth's zones for `light`: [`classify`] of the session's area reference (traced the
/// first time it is asked for).
pub fn area_truth(
    session: &mut Session,
    geometry: &ZoneGeometry,
    light: usize,
) -> anyhow::Result<Vec<Zone>> {
    let lights = session.scene.lights.len();
    let area = session.reference(penumbra_render::Reference::Area)?;
    Ok(classify(geometry, &area.values, lights, light))
}

/// The zones as an RGBA8 image ([`Zone::color`]), pixel for pixel.
pub fn zone_image(zones: &[Zone]) -> Vec<u8> {
    zones.iter().flat_map(|z| z.color()).collect()
}

/// Pixels per zone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZoneCounts(pub [usize; Zone::COUNT]);

impl ZoneCounts {
    /// Pixels in `zone`.
    pub fn get(&self, zone: Zone) -> usize {
        self.0[zone.index()]
    }

    /// Each zone of [`Zone::ALL`] with its count.
    pub fn iter(&self) -> impl Iterator<Item = (Zone, usize)> + '_ {
        Zone::ALL.iter().map(|&z| (z, self.get(z)))
    }

    /// Penumbra pixels, inner and outer.
    pub fn penumbra(&self) -> usize {
        self.get(Zone::InnerPenumbra) + self.get(Zone::OuterPenumbra)
    }
}

/// Pixels per zone of `zones`.
pub fn counts(zones: &[Zone]) -> ZoneCounts {
    counts_where(zones, |_| true)
}

/// Pixels per zone among those for which `keep(pixel)` holds (one object's:
/// `|i| geometry.receiver[i] == object`).
pub fn counts_where(zones: &[Zone], keep: impl Fn(usize) -> bool) -> ZoneCounts {
    let mut c = ZoneCounts::default();
    for (i, z) in zones.iter().enumerate() {
        if keep(i) {
            c.0[z.index()] += 1;
        }
    }
    c
}

/// Per zone of [`Zone::ALL`]: the pixels `truth` puts in it, and how many of those
/// `technique` puts in it too. Pixels past the shorter of the two are left out.
pub fn agreement(truth: &[Zone], technique: &[Zone]) -> Vec<(Zone, usize, usize)> {
    let mut rows: Vec<(Zone, usize, usize)> = Zone::ALL.iter().map(|&z| (z, 0, 0)).collect();
    for (t, m) in truth.iter().zip(technique) {
        let row = &mut rows[t.index()];
        row.1 += 1;
        row.2 += (t == m) as usize;
    }
    rows
}
