//! Geometric ray origins: where the truth's rays start, and which way a surface point faces.
//!
//! The truth for a point on a flat facet is the facet's **geometric** visibility, as
//! production ray tracers define it (pbrt-v4's `OffsetRayOrigin`, Mitsuba 3, Cycles):
//! 1. the rasterised point is **snapped onto its facet**: moved along the camera's ray through
//!    it onto the plane of the triangle the rasteriser drew there (the G-buffer's triangle id),
//!    so interpolation error never leaves it off the plane ([`snap_to_plane`]);
//! 2. its normal is the **facet's** geometric normal turned toward the camera (the side that is
//!    seen, [`seen_normal`]); a light direction below that plane is blocked by the facet itself
//!    (V = 0 for a hard light, that sample blocked for an area light: [`above`]);
//! 3. rays leave from the facet's lit side, offset along that normal by Wächter & Binder's
//!    integer-ULP bound ("A Fast and Robust Method for Avoiding Self-Intersection", Ray
//!    Tracing Gems ch. 6, [`offset_origin`]): 256 units in the last place of each coordinate
//!    scaled by the normal's component, a fixed 1/65536 where a coordinate is within 1/32 of
//!    zero (where ULPs vanish). The offset follows the coordinates' magnitude, not the scene's
//!    size.
//!
//! Shading normals change the lighting, not the visibility: in the *terminator band*, where the
//! smooth normal faces the light but the facet does not ([`in_terminator_band`]), the truth is
//! the facet's own shadow. The GPU's rays (`ray-traced`, `rtao`, `hybrid`) follow the same
//! rules in `shaders/common/facet.wgsl`, from the same planes ([`facet_planes`], uploaded by the
//! renderer).

use glam::{Vec3, Vec4Swizzles};

/// The G-buffer's triangle id where no triangle was drawn.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Wächter & Binder's constants: coordinates within `ORIGIN` of 0 move by `FLOAT_SCALE` × n,
/// the others by `INT_SCALE` × n ULPs.
pub const OFFSET_ORIGIN: f32 = 1.0 / 32.0;
/// The offset, world units per unit of the normal's component, of a coordinate within
/// [`OFFSET_ORIGIN`] of 0 (`OFFSET_FLOAT_SCALE` in `facet.wgsl` too).
pub const OFFSET_FLOAT_SCALE: f32 = 1.0 / 65536.0;
/// The offset, ULPs per unit of the normal's component, of every other coordinate
/// (`OFFSET_INT_SCALE` in `facet.wgsl` too).
pub const OFFSET_INT_SCALE: f32 = 256.0;

/// A triangle's plane: its unit geometric normal n (the winding's, (b − a) × (c − a)) and
/// d = n · a, as `[n.x, n.y, n.z, d]`; all zero for a degenerate triangle.
pub fn facet_plane(t: [Vec3; 3]) -> [f32; 4] {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
    if n == Vec3::ZERO {
        return [0.0; 4];
    }
    [n.x, n.y, n.z, n.dot(t[0])]
}

/// [`facet_plane`] of every triangle, in their order (a scene's `triangles_ws()`).
pub fn facet_planes(triangles_ws: &[[Vec3; 3]]) -> Vec<[f32; 4]> {
    triangles_ws.iter().map(|t| facet_plane(*t)).collect()
}

/// The plane's normal turned toward `eye`: the side of the facet the camera sees. Zero for a
/// degenerate plane.
pub fn seen_normal(plane: [f32; 4], eye: Vec3) -> Vec3 {
    let p = glam::Vec4::from_array(plane);
    let n = p.xyz();
    if n.dot(eye) - p.w >= 0.0 { n } else { -n }
}

/// `p` moved along the eye's ray through it onto the plane (`p` itself where that ray runs
/// along the plane). The correction is computed relative to `p`, which already lies within
/// interpolation error of the plane, so its rounding is that of `p`'s coordinates.
pub fn snap_to_plane(plane: [f32; 4], eye: Vec3, p: Vec3) -> Vec3 {
    let q = glam::Vec4::from_array(plane);
    let n = q.xyz();
    let ray = p - eye;
    let across = n.dot(ray);
    if across.abs() <= f32::MIN_POSITIVE {
        return p;
    }
    let t = (q.w - n.dot(p)) / across;
    p + ray * t
}

/// Wächter & Binder's offset of a ray origin `p` along the unit normal `n` (Ray Tracing Gems,
/// ch. 6, listing 6-1): each coordinate moves `INT_SCALE × n` units in its last place, or
/// `FLOAT_SCALE × n` where it is within `ORIGIN` of zero.
pub fn offset_origin(p: Vec3, n: Vec3) -> Vec3 {
    let one = |p: f32, n: f32| {
        if p.abs() < OFFSET_ORIGIN {
            return p + OFFSET_FLOAT_SCALE * n;
        }
        // Truncation toward zero, as the C++ int conversion (and WGSL's i32()).
        let of = (OFFSET_INT_SCALE * n) as i32;
        let bits = p.to_bits() as i32;
        let moved = if p < 0.0 {
            bits.wrapping_sub(of)
        } else {
            bits.wrapping_add(of)
        };
        f32::from_bits(moved as u32)
    };
    Vec3::new(one(p.x, n.x), one(p.y, n.y), one(p.z, n.z))
}

/// Does direction `dir` leave the facet (normal `n`, turned to the seen side) above its plane?
/// A direction on or below it is blocked by the facet itself.
pub fn above(n: Vec3, dir: Vec3) -> bool {
    n.dot(dir) > 0.0
}

/// The terminator band, for one pixel and light: the shading normal faces the light
/// (`shading · to_light > 0`, the rule pixels are scored by) while the facet does not. The one
/// test for it: the taxonomy's `TurnedAway` and the JSON's `terminator_px` both call this.
pub fn in_terminator_band(shading: Vec3, facet: Vec3, to_light: Vec3) -> bool {
    shading.dot(to_light) > 0.0 && !above(facet, to_light)
}

/// A frame's surface points as the truth traces them: each pixel's point snapped onto the
/// facet drawn there and that facet's normal turned toward the camera (NaN where no surface,
/// or where the triangle id names no triangle of `planes`, or a degenerate one).
#[derive(Clone, Debug, Default)]
pub struct GeometricSurfaces {
    /// Per pixel, the world-space point snapped onto its facet.
    pub positions: Vec<[f32; 3]>,
    /// Per pixel, the facet's unit geometric normal turned toward the camera.
    pub normals: Vec<[f32; 3]>,
}

impl GeometricSurfaces {
    /// From the rasteriser's points (`positions`, NaN where no surface) and the triangle drawn
    /// at each pixel (`triangles`, [`NO_TRIANGLE`] where none), seen from `eye`.
    pub fn new(
        planes: &[[f32; 4]],
        eye: Vec3,
        positions: &[[f32; 3]],
        triangles: &[u32],
    ) -> GeometricSurfaces {
        let none = [f32::NAN; 3];
        let (positions, normals) = positions
            .iter()
            .zip(
                triangles
                    .iter()
                    .copied()
                    .chain(std::iter::repeat(NO_TRIANGLE)),
            )
            .map(|(p, tri)| {
                let p = Vec3::from_array(*p);
                let plane = planes.get(tri as usize).copied().unwrap_or([0.0; 4]);
                let n = seen_normal(plane, eye);
                if !p.is_finite() || n == Vec3::ZERO {
                    return (none, none);
                }
                (snap_to_plane(plane, eye, p).to_array(), n.to_array())
            })
            .unzip();
        GeometricSurfaces { positions, normals }
    }

    /// The surfaces as [`crate::trace_frame`] takes them.
    pub fn surfaces(&self, width: usize) -> crate::Surfaces<'_> {
        crate::Surfaces {
            width,
            positions: &self.positions,
            normals: &self.normals,
        }
    }

    /// Pixel `i`'s facet normal (NaN where no surface).
    pub fn normal(&self, i: usize) -> Vec3 {
        Vec3::from_array(self.normals[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    /// A point snapped onto a facet lies on its plane within the rounding bound of its
    /// coordinates (4 × the ULP of each coordinate weighted by the normal, plus the plane's own
    /// d): snapping leaves nothing but rounding, on triangles 1 cm to 100 m from the origin;
    /// and the offset origin is farther than that bound above the plane, on the seen side.
    #[test]
    fn snapped_points_lie_on_their_plane() {
        let mut rng = Rng::new(5);
        let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
        for k in 0..2000 {
            let scale = [0.01f32, 1.0, 100.0][k % 3];
            let c = Vec3::new(r(scale), r(scale), r(scale));
            let tri = [
                c,
                c + Vec3::new(r(scale), r(scale), r(scale)) * 0.1,
                c + Vec3::new(r(scale), r(scale), r(scale)) * 0.1,
            ];
            let plane = facet_plane(tri);
            if plane == [0.0; 4] {
                continue;
            }
            let eye = Vec3::new(r(scale), r(scale), r(scale)) * 3.0;
            // A point on the triangle, pushed off its plane as interpolation error might.
            let (u, v) = (r(0.5).abs(), r(0.5).abs());
            let on = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * v;
            let n = Vec3::new(plane[0], plane[1], plane[2]);
            let p = on + n * r(1e-4 * scale);
            let s = snap_to_plane(plane, eye, p);
            // The rounding bound of a point on the plane: each coordinate's ULP weighted by
            // the normal's component, and the ULP of the plane's stored distance d.
            let ulp = |x: f32| (x.abs().max(f32::MIN_POSITIVE) * f32::EPSILON) as f64;
            let bound = (0..3).map(|i| n[i].abs() as f64 * ulp(s[i])).sum::<f64>() + ulp(plane[3]);
            // The plane's distance in f64, from the f32 corner and normal.
            let d = |x: Vec3| {
                let (x, a) = (x.as_dvec3(), tri[0].as_dvec3());
                (x - a).dot(n.as_dvec3())
            };
            assert!(
                d(s).abs() <= 4.0 * bound,
                "scale {scale}: {:.3e} off the plane (bound {bound:.3e})",
                d(s)
            );
            // The snapped point stays on the camera's ray through p.
            let along = (s - eye).normalize().dot((p - eye).normalize());
            assert!(along > 1.0 - 1e-5, "{along}");
            // And the offset origin lies on the seen side, beyond that bound.
            let seen = seen_normal(plane, eye);
            let o = offset_origin(s, seen);
            assert!(
                d(o) * (seen.dot(n) as f64) > 4.0 * bound,
                "origin {:.3e} above the plane (bound {bound:.3e})",
                d(o)
            );
        }
    }

    #[test]
    fn the_seen_normal_faces_the_eye() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Z]; // (b − a) × (c − a) = X × Z = −Y
        let plane = facet_plane(tri);
        assert_eq!(plane, [0.0, -1.0, 0.0, 0.0]);
        assert_eq!(seen_normal(plane, Vec3::new(0.3, 2.0, 0.1)), Vec3::Y);
        assert_eq!(seen_normal(plane, Vec3::new(0.3, -2.0, 0.1)), Vec3::NEG_Y);
        assert_eq!(
            seen_normal(facet_plane([Vec3::ZERO; 3]), Vec3::Y),
            Vec3::ZERO
        );
    }

    /// The offset moves each coordinate by a fixed number of ULPs scaled by the normal (so the
    /// move grows with the coordinate), and by 1/65536 × n near zero.
    #[test]
    fn the_offset_follows_the_coordinates() {
        let n = Vec3::new(0.0, 1.0, 0.0);
        let near_zero = offset_origin(Vec3::new(5.0, 0.0, -3.0), n);
        assert_eq!(near_zero, Vec3::new(5.0, OFFSET_FLOAT_SCALE, -3.0));
        for y in [1.0f32, 100.0, -100.0, 1e4] {
            let o = offset_origin(Vec3::new(0.0, y, 0.0), n);
            let ulp = y.abs() * f32::EPSILON; // one ULP at |y| a power of ten or two: ≤ this
            let moved = o.y - y;
            assert!(moved > 0.0, "moves toward +n at y = {y}");
            assert!(
                moved >= 128.0 * ulp && moved <= 256.0 * ulp,
                "y = {y}: {moved:e} against {ulp:e}"
            );
        }
    }

    #[test]
    fn the_terminator_band_is_shading_toward_facet_away() {
        let l = Vec3::Y;
        let up = Vec3::new(0.0, 1.0, 0.0);
        let tilted = Vec3::new(1.0, -0.05, 0.0).normalize();
        assert!(in_terminator_band(up, tilted, l));
        assert!(!in_terminator_band(up, up, l));
        assert!(
            !in_terminator_band(-up, tilted, l),
            "attached: not the band"
        );
    }
}
