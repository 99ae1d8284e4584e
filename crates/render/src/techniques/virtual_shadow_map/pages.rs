//! The virtual shadow map's pages, on the CPU: the clipmap's levels (each a virtual map of
//! [`PAGES`]² pages of [`PAGE`]² texels, the texel doubling level after level), which page a
//! surface point needs, and the physical pool's cache: which virtual pages hold a physical
//! page, which must be drawn this frame, which are kept from earlier frames, and which a
//! moved caster invalidates.

use std::collections::HashMap;

use glam::{IVec2, Vec2};

/// Texels per page side.
pub const PAGE: u32 = 128;
/// Pages per virtual map side: 128 × 128 texels = 16,384² texels a level.
pub const PAGES: u32 = 128;
/// Clipmap levels at most (the uniform's window origins hold this many).
pub const MAX_LEVELS: u32 = 16;

/// The clipmap's geometry in light space: level `i`'s texel is `texel0` × 2^i world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clipmap {
    /// World size of a texel of level 0.
    pub texel0: f32,
    /// Levels (1 to [`MAX_LEVELS`]).
    pub levels: u32,
}

impl Clipmap {
    /// World size of one texel of `level`.
    pub fn texel(&self, level: u32) -> f32 {
        self.texel0 * (1u32 << level) as f32
    }

    /// World size of one page of `level`.
    pub fn page_world(&self, level: u32) -> f32 {
        self.texel(level) * PAGE as f32
    }

    /// The level whose texel is closest below a pixel's `footprint` (world units): the finest
    /// level not finer than the screen needs, clamped to the levels there are. The shader
    /// (`level_for` in `vsm.wgsl`) computes the same. `bias` is added to the level before it
    /// is rounded down (negative: finer texels, more pages).
    pub fn level_for(&self, footprint: f32, bias: f32) -> u32 {
        let l = ((footprint / self.texel0).log2() + bias).floor();
        if l.is_nan() || l < 0.0 {
            0
        } else {
            (l as u32).min(self.levels - 1)
        }
    }

    /// The first page (light-space page coordinates) of `level`'s window: [`PAGES`]² pages
    /// around `centre` (the camera in light space), snapped to whole pages, so that a page's
    /// world rectangle never changes while the camera moves.
    pub fn window_origin(&self, level: u32, centre: Vec2) -> IVec2 {
        let p = (centre / self.page_world(level)).floor().as_ivec2();
        p - IVec2::splat(PAGES as i32 / 2)
    }
}

/// One virtual page: its level and its light-space page coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PageKey {
    /// The clipmap level.
    pub level: u32,
    /// Page column and row in light space (page `x` spans `x` × page_world to `x + 1` ×).
    pub x: i32,
    /// See `x`.
    pub y: i32,
}

impl PageKey {
    /// Its light-space rectangle (min, max).
    pub fn rect(&self, clip: &Clipmap) -> (Vec2, Vec2) {
        let w = clip.page_world(self.level);
        let min = Vec2::new(self.x as f32, self.y as f32) * w;
        (min, min + Vec2::splat(w))
    }
}

/// What one frame's allocation did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Allocation {
    /// Pages requested (distinct).
    pub requested: usize,
    /// Requested pages that must be drawn this frame (new, or invalidated), with their slots.
    pub draw: Vec<(PageKey, u32)>,
    /// Requested pages that were already drawn and kept.
    pub cached: usize,
    /// Requested pages the pool had no room for (their lookups fall back to a coarser level).
    pub missing: usize,
}

/// The physical pool: `slots` pages, each holding one virtual page until it is evicted (the
/// least recently requested first) or invalidated.
pub struct PageCache {
    map: HashMap<PageKey, u32>,
    /// Per slot: the page in it and the frame it was last requested in.
    slots: Vec<Option<(PageKey, u64)>>,
    free: Vec<u32>,
    frame: u64,
}

impl PageCache {
    /// An empty pool of `slots` pages.
    pub fn new(slots: u32) -> PageCache {
        PageCache {
            map: HashMap::new(),
            slots: vec![None; slots as usize],
            free: (0..slots).rev().collect(),
            frame: 0,
        }
    }

    /// Every page dropped (the light or the depth range changed).
    pub fn clear(&mut self) {
        *self = PageCache::new(self.slots.len() as u32);
    }

    /// Pages held.
    pub fn held(&self) -> usize {
        self.map.len()
    }

    /// The slot holding `key`, if any.
    pub fn slot_of(&self, key: &PageKey) -> Option<u32> {
        self.map.get(key).copied()
    }

    /// One frame's requests (any order, duplicates allowed): coarser levels first, each
    /// requested page kept where it is held, else given a free slot, else the slot of the
    /// page least recently requested before this frame.
    pub fn allocate(&mut self, requests: &mut Vec<PageKey>) -> Allocation {
        self.frame += 1;
        requests.sort_unstable_by(|a, b| b.level.cmp(&a.level).then(a.cmp(b)));
        requests.dedup();
        let mut out = Allocation {
            requested: requests.len(),
            ..Default::default()
        };
        for &key in requests.iter() {
            if let Some(&s) = self.map.get(&key) {
                self.slots[s as usize] = Some((key, self.frame));
                out.cached += 1;
                continue;
            }
            let Some(s) = self.free.pop().or_else(|| self.evict()) else {
                out.missing += 1;
                continue;
            };
            self.slots[s as usize] = Some((key, self.frame));
            self.map.insert(key, s);
            out.draw.push((key, s));
        }
        out
    }

    /// The slot of the page least recently requested before this frame, emptied.
    fn evict(&mut self) -> Option<u32> {
        let (s, key) = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.filter(|(_, f)| *f < self.frame).map(|e| (i, e)))
            .min_by_key(|(_, (_, f))| *f)
            .map(|(i, (k, _))| (i as u32, k))?;
        self.map.remove(&key);
        self.slots[s as usize] = None;
        Some(s)
    }

    /// Drops every held page whose light-space rectangle overlaps `min`..`max` (a caster's
    /// footprint in light space: an orthographic map stores a caster only there), at every
    /// level; returns how many. They are drawn again when next requested.
    pub fn invalidate(&mut self, clip: &Clipmap, min: Vec2, max: Vec2) -> usize {
        let hit: Vec<(PageKey, u32)> = self
            .map
            .iter()
            .filter(|(k, _)| {
                let (a, b) = k.rect(clip);
                a.x < max.x && min.x < b.x && a.y < max.y && min.y < b.y
            })
            .map(|(k, s)| (*k, *s))
            .collect();
        for (k, s) in &hit {
            self.map.remove(k);
            self.slots[*s as usize] = None;
            self.free.push(*s);
        }
        hit.len()
    }

    /// The page table: per level, [`PAGES`]² entries over its window (origins from
    /// [`Clipmap::window_origin`]), the slot + 1 of each held page, 0 where none; rows of
    /// level `l` from `l` × PAGES.
    pub fn table(&self, clip: &Clipmap, origins: &[IVec2]) -> Vec<u32> {
        let n = PAGES as usize;
        let mut t = vec![0u32; n * n * clip.levels as usize];
        for (k, s) in &self.map {
            let Some(o) = origins.get(k.level as usize) else {
                continue;
            };
            let (x, y) = (k.x - o.x, k.y - o.y);
            if (0..PAGES as i32).contains(&x) && (0..PAGES as i32).contains(&y) {
                t[(k.level as usize * n + y as usize) * n + x as usize] = s + 1;
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLIP: Clipmap = Clipmap {
        texel0: 1.0 / 1024.0,
        levels: 8,
    };

    /// Level choice: the texel not above the footprint; a page's rectangle is whole pages.
    #[test]
    fn levels_follow_the_footprint() {
        assert_eq!(CLIP.level_for(1.0 / 1024.0, 0.0), 0);
        assert_eq!(CLIP.level_for(1.5 / 1024.0, 0.0), 0);
        assert_eq!(CLIP.level_for(2.0 / 1024.0, 0.0), 1);
        assert_eq!(CLIP.level_for(0.0, 0.0), 0);
        assert_eq!(CLIP.level_for(1e9, 0.0), 7);
        let k = PageKey {
            level: 3,
            x: -2,
            y: 5,
        };
        let (a, b) = k.rect(&CLIP);
        let w = 8.0 * 128.0 / 1024.0;
        assert_eq!(
            (a, b),
            (Vec2::new(-2.0 * w, 5.0 * w), Vec2::new(-w, 6.0 * w))
        );
        // The window is centred on the camera, in whole pages.
        let o = CLIP.window_origin(3, Vec2::new(0.5 * w, -0.5 * w));
        assert_eq!(o, IVec2::new(-64, -65));
    }

    fn keys(n: i32, level: u32) -> Vec<PageKey> {
        (0..n).map(|x| PageKey { level, x, y: 0 }).collect()
    }

    /// A still second frame draws nothing: every page is kept. A new page takes a free
    /// slot; a full pool evicts the least recently requested, never one of this frame's.
    #[test]
    fn still_frames_draw_nothing_and_the_pool_evicts_the_oldest() {
        let mut c = PageCache::new(4);
        let a = c.allocate(&mut keys(3, 0));
        assert_eq!((a.requested, a.draw.len(), a.cached), (3, 3, 0));
        let b = c.allocate(&mut keys(3, 0));
        assert_eq!(
            (b.requested, b.draw.len(), b.cached, b.missing),
            (3, 0, 3, 0)
        );
        // pages 1, 2 then 3, 4: page 3 takes the free slot, page 4 evicts page 0 (the oldest)
        c.allocate(&mut vec![
            PageKey {
                level: 0,
                x: 1,
                y: 0,
            },
            PageKey {
                level: 0,
                x: 2,
                y: 0,
            },
        ]);
        let d = c.allocate(&mut vec![
            PageKey {
                level: 0,
                x: 3,
                y: 0,
            },
            PageKey {
                level: 0,
                x: 4,
                y: 0,
            },
        ]);
        assert_eq!(d.draw.len(), 2);
        assert_eq!(
            c.slot_of(&PageKey {
                level: 0,
                x: 0,
                y: 0
            }),
            None
        );
        assert!(
            c.slot_of(&PageKey {
                level: 0,
                x: 1,
                y: 0
            })
            .is_some()
        );
        // more requests than slots: the coarse level first, the rest missing
        let mut many = keys(5, 0);
        many.push(PageKey {
            level: 2,
            x: 0,
            y: 0,
        });
        let e = c.allocate(&mut many);
        assert_eq!((e.requested, e.missing), (6, 2));
        assert!(
            c.slot_of(&PageKey {
                level: 2,
                x: 0,
                y: 0
            })
            .is_some()
        );
    }

    /// Invalidating a caster's light-space footprint drops exactly the held pages that
    /// overlap it, at every level, and they are drawn again when requested; the others stay.
    #[test]
    fn a_moved_caster_invalidates_only_its_pages() {
        let mut c = PageCache::new(64);
        let mut req: Vec<PageKey> = (0..4)
            .flat_map(|x| (0..4).map(move |y| PageKey { level: 0, x, y }))
            .collect();
        req.push(PageKey {
            level: 2,
            x: 0,
            y: 0,
        });
        c.allocate(&mut req.clone());
        let w = CLIP.page_world(0);
        // inside page (1, 1) of level 0, and so inside level 2's page (0, 0) (4 × as wide)
        let n = c.invalidate(&CLIP, Vec2::splat(1.2 * w), Vec2::splat(1.8 * w));
        assert_eq!(n, 2);
        let again = c.allocate(&mut req);
        let drawn: Vec<PageKey> = again.draw.iter().map(|d| d.0).collect();
        assert_eq!(
            drawn,
            vec![
                PageKey {
                    level: 2,
                    x: 0,
                    y: 0
                },
                PageKey {
                    level: 0,
                    x: 1,
                    y: 1
                }
            ]
        );
        assert_eq!(again.cached, 15);
    }

    /// The page table holds slot + 1 at each held page's place in its level's window.
    #[test]
    fn the_table_maps_windows_to_slots() {
        let mut c = PageCache::new(8);
        c.allocate(&mut vec![PageKey {
            level: 1,
            x: 10,
            y: -3,
        }]);
        let origins = vec![IVec2::ZERO, IVec2::new(0, -64)];
        let clip = Clipmap {
            texel0: 1.0,
            levels: 2,
        };
        let t = c.table(&clip, &origins);
        let n = PAGES as usize;
        let at = (n + 61) * n + 10;
        assert_eq!(
            t[at],
            c.slot_of(&PageKey {
                level: 1,
                x: 10,
                y: -3
            })
            .map_or(0, |s| s + 1)
        );
        assert_eq!(t.iter().filter(|&&e| e != 0).count(), 1);
    }
}
