//! One light's virtual shadow map on the CPU: its light space (the map family's frustum fit to
//! the whole scene: orthographic for a sun, perspective from a point or spot light), its
//! clipmap, the pages this frame's surface points request, and the pages to draw.

use glam::{IVec2, Mat4, Vec2, Vec3, Vec4};
use penumbra_scene::{Aabb, Light};

use super::pages::{Allocation, Clipmap, MAX_LEVELS, PAGE, PAGES, PageCache, PageKey};
use crate::light_space::fit_light_frustum;

/// Texels of level 0 across the light's whole extent (the scene's diagonal for a sun, the
/// frustum's image plane for a point or spot light), rounded to a power of two: level 0's texel
/// is 2⁻²⁰ of it, so the 16 levels reach from far finer than any pixel to the whole scene.
const LEVEL0_TEXELS_LOG2: i32 = 20;

/// What decides whether cached pages still hold: the light's space and the pool.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightKey {
    view: Mat4,
    near: f32,
    far: f32,
    texel0: f32,
    upload: u64,
}

/// A light's space, clipmap, cache and this frame's pages.
pub struct LightPages {
    /// World to the light's view.
    pub view: Mat4,
    /// Perspective (point and spot lights) rather than orthographic (a sun).
    pub perspective: bool,
    /// Depth range along the light's axis.
    pub near: f32,
    /// See `near`.
    pub far: f32,
    /// The clipmap's levels.
    pub clip: Clipmap,
    /// Each level's window origin (pages) this frame.
    pub origins: Vec<IVec2>,
    /// The physical pool's contents.
    pub cache: PageCache,
    key: Option<LightKey>,
    /// The bounds the light space was fitted to, grown by a tenth: objects moving inside
    /// them keep it (and the pages they do not touch).
    fit_bounds: Option<Aabb>,
    /// This frame's allocation.
    pub alloc: Allocation,
    /// The page table as last uploaded.
    pub table: Vec<u32>,
}

/// The power of two nearest below `x`.
fn pow2_below(x: f32) -> f32 {
    2f32.powi(x.max(1e-30).log2().floor() as i32)
}

impl LightPages {
    /// An empty map of `slots` physical pages.
    pub fn new(slots: u32) -> LightPages {
        LightPages {
            view: Mat4::IDENTITY,
            perspective: false,
            near: 0.0,
            far: 1.0,
            clip: Clipmap {
                texel0: 1.0,
                levels: MAX_LEVELS,
            },
            origins: Vec::new(),
            cache: PageCache::new(slots),
            key: None,
            fit_bounds: None,
            alloc: Allocation::default(),
            table: Vec::new(),
        }
    }

    /// The light's space for this frame: fitted to the scene's bounds grown by a tenth, and
    /// kept while the scene stays inside them (an object moving within the scene keeps every
    /// page it does not touch); every cached page is dropped where it changed.
    pub fn fit(&mut self, light: &Light, bounds: &Aabb, upload: u64) {
        let inside = self
            .fit_bounds
            .is_some_and(|f| f.min.cmple(bounds.min).all() && f.max.cmpge(bounds.max).all());
        let grown = if inside {
            self.fit_bounds.unwrap_or(*bounds)
        } else {
            let m = glam::Vec3::splat(0.05 * bounds.extent().length());
            Aabb {
                min: bounds.min - m,
                max: bounds.max + m,
            }
        };
        self.fit_bounds = Some(grown);
        let f = fit_light_frustum(light, &grown);
        let extent = if f.perspective {
            2.0 / f.proj.x_axis.x // 2 tan(half-angle): the image plane at unit distance
        } else {
            grown.extent().length()
        };
        let key = LightKey {
            view: f.view,
            near: f.near,
            far: f.far,
            texel0: pow2_below(extent) / 2f32.powi(LEVEL0_TEXELS_LOG2),
            upload,
        };
        if self.key != Some(key) {
            self.cache.clear();
        }
        self.key = Some(key);
        self.view = f.view;
        self.perspective = f.perspective;
        self.near = f.near;
        self.far = f.far;
        self.clip.texel0 = key.texel0;
    }

    /// Drops the pages a caster's world box touches (its light-space footprint; for a point
    /// or spot light, every page where the box reaches behind the light). Returns how many.
    pub fn invalidate_box(&mut self, b: &Aabb) -> usize {
        let corners = b.corners().map(|p| self.to_light(p));
        if self.perspective && corners.iter().any(|(_, d)| *d <= 0.0) {
            let n = self.cache.held();
            self.cache.clear();
            return n;
        }
        let min = corners
            .iter()
            .fold(Vec2::splat(f32::MAX), |m, c| m.min(c.0));
        let max = corners
            .iter()
            .fold(Vec2::splat(f32::MIN), |m, c| m.max(c.0));
        self.cache.invalidate(&self.clip, min, max)
    }

    /// Light-space position (x, y) and depth of a world point.
    pub fn to_light(&self, p: Vec3) -> (Vec2, f32) {
        let v = self.view.transform_point3(p);
        let d = -v.z;
        if self.perspective {
            (Vec2::new(v.x, v.y) / d.max(1e-6), d)
        } else {
            (Vec2::new(v.x, v.y), d)
        }
    }

    /// Each level's window around the camera (for a point or spot light, around where the
    /// camera is on its image plane, or its axis when the camera is behind it).
    pub fn place_windows(&mut self, camera: Vec3) {
        let (xy, d) = self.to_light(camera);
        let centre = if self.perspective && d <= 0.0 {
            Vec2::ZERO
        } else {
            xy
        };
        self.origins = (0..self.clip.levels)
            .map(|l| self.clip.window_origin(l, centre))
            .collect();
    }

    /// The pages the surface points need: each at its level (and the next coarser one where
    /// it is within rounding of that one's boundary; where the shader rounds to the finer one
    /// instead, its lookup falls back to the coarser page), with the pages within `margin`
    /// texels of it (the filter's taps, the normal offset).
    pub fn requests(&self, points: &[Vec3], look: &Look) -> Vec<PageKey> {
        let n = PAGES as usize;
        let mut bits = vec![0u64; (self.clip.levels as usize * n * n).div_ceil(64)];
        for &p in points.iter().filter(|p| p.is_finite()) {
            let (xy, d) = self.to_light(p);
            if self.perspective && d <= self.near {
                continue;
            }
            let mut fp = (p - look.camera).length() * look.pixel_angle;
            if self.perspective {
                fp /= d;
            }
            let level = self.clip.level_for(fp, look.level_bias);
            // Within rounding of the next level's boundary, the shader may choose that one.
            let x = (fp / self.clip.texel0).log2() + look.level_bias;
            let near_next = x - x.floor() > 0.999;
            let top = if near_next { level + 2 } else { level + 1 };
            for lv in level..top.min(self.clip.levels) {
                let t = xy / self.clip.texel(lv);
                let lo = ((t - Vec2::splat(look.margin)) / PAGE as f32)
                    .floor()
                    .as_ivec2();
                let hi = ((t + Vec2::splat(look.margin)) / PAGE as f32)
                    .floor()
                    .as_ivec2();
                let o = self.origins[lv as usize];
                for y in lo.y..=hi.y {
                    for x in lo.x..=hi.x {
                        let (wx, wy) = (x - o.x, y - o.y);
                        if (0..n as i32).contains(&wx) && (0..n as i32).contains(&wy) {
                            let i = (lv as usize * n + wy as usize) * n + wx as usize;
                            bits[i / 64] |= 1 << (i % 64);
                        }
                    }
                }
            }
        }
        let mut keys = Vec::new();
        for (w, &b) in bits.iter().enumerate() {
            let mut b = b;
            while b != 0 {
                let i = w * 64 + b.trailing_zeros() as usize;
                b &= b - 1;
                let (lv, rest) = (i / (n * n), i % (n * n));
                let o = self.origins[lv];
                keys.push(PageKey {
                    level: lv as u32,
                    x: o.x + (rest % n) as i32,
                    y: o.y + (rest / n) as i32,
                });
            }
        }
        keys
    }

    /// The projection that draws page `k` into its viewport: its light-space rectangle, the
    /// light's depth range.
    pub fn page_view_proj(&self, k: &PageKey) -> Mat4 {
        let (a, b) = k.rect(&self.clip);
        let (n, f) = (self.near, self.far);
        if !self.perspective {
            return Mat4::orthographic_rh(a.x, b.x, a.y, b.y, n, f) * self.view;
        }
        // An off-centre perspective: x/d in [a.x, b.x] to [-1, 1], glam's perspective_rh depth.
        let c = (a + b) * 0.5;
        let h = (b - a) * 0.5;
        let proj = Mat4::from_cols(
            Vec4::new(1.0 / h.x, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 1.0 / h.y, 0.0, 0.0),
            Vec4::new(c.x / h.x, c.y / h.y, f / (n - f), -1.0),
            Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
        );
        proj * self.view
    }

    /// The page table with bit 31 set on the pages drawn this frame.
    pub fn frame_table(&self) -> Vec<u32> {
        let mut t = self.cache.table(&self.clip, &self.origins);
        let n = PAGES as i32;
        for (k, _) in &self.alloc.draw {
            let o = self.origins[k.level as usize];
            let (x, y) = (k.x - o.x, k.y - o.y);
            if (0..n).contains(&x) && (0..n).contains(&y) {
                t[((k.level as i32 * n + y) * n + x) as usize] |= 0x8000_0000;
            }
        }
        t
    }
}

/// How the camera sees the surface points (for their levels).
pub struct Look {
    /// The camera's position.
    pub camera: Vec3,
    /// The angle one pixel spans (2 tan(fov / 2) / height).
    pub pixel_angle: f32,
    /// Added to the level (`level_bias`).
    pub level_bias: f32,
    /// Texels around a point whose pages it needs (the filter's radius, the normal offset).
    pub margin: f32,
}
