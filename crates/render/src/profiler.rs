//! The frame's profiler: named scopes timed by GPU timestamps written into the command stream
//! (where the adapter has `TIMESTAMP_QUERY_INSIDE_ENCODERS`), and CPU stages timed by the
//! caller. Every technique times its own passes through the [`Profiler`] in its
//! `FrameContext` ("light 0: depth", "visibility", "extrude", …); the renderer adds the
//! frame's own ("gbuffer", "technique", "lighting") and reads the times once the frame is done.
//!
//! The query set and its buffers are made once, for [`MAX_TIMESTAMPS`] stamps: a frame that
//! asks for more times its first scopes and reports the rest without GPU times.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use crate::error::RenderError;
use crate::gpu::Gpu;

/// Timestamps per frame (two per scope).
pub const MAX_TIMESTAMPS: u32 = 256;

/// The time one stage of a frame took (one light's extrusion, its stencil pass…).
#[derive(Clone, Debug, PartialEq)]
pub struct StageTime {
    /// The scope's name as its pass gave it ("gbuffer", "light 0: depth", …).
    pub name: String,
    /// GPU time from timestamps around the stage.
    pub gpu_ms: Option<f64>,
    /// CPU wall time, for stages that run on the CPU.
    pub cpu_ms: Option<f64>,
}

struct Stamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    period_ns: f32,
}

/// A scope begun with [`Profiler::begin`], ended with [`Profiler::end`].
#[derive(Clone, Copy, Debug)]
pub struct Scope(usize);

enum Entry {
    /// Timestamps `begin` and `end` (None where the budget ran out or there are none).
    Gpu(String, Option<(u32, u32)>),
    Cpu(String, f64),
}

/// One frame's named scopes and their times: GPU scopes between two timestamps written into
/// the command stream, CPU stages as the caller measured them. A renderer keeps one (its query
/// set is made once); [`Profiler::start_frame`] forgets the last frame's scopes.
pub struct Profiler {
    /// Records nothing ([`Profiler::silent`]).
    silent: bool,
    stamps: Option<Stamps>,
    next: Cell<u32>,
    /// Timed scopes begun and not yet ended: each has a stamp kept for its end.
    open: Cell<u32>,
    entries: RefCell<Vec<Entry>>,
}

impl Profiler {
    /// A profiler for `gpu`; without timestamp queries its GPU scopes have no times.
    pub fn new(gpu: &Gpu) -> Profiler {
        let stamps = gpu.timestamps.then(|| {
            let buf = |usage| {
                gpu.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamps"),
                    size: 8 * MAX_TIMESTAMPS as u64,
                    usage,
                    mapped_at_creation: false,
                })
            };
            Stamps {
                set: gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: MAX_TIMESTAMPS,
                }),
                resolve: buf(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
                read: buf(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
                period_ns: gpu.queue.get_timestamp_period(),
            }
        });
        Profiler {
            silent: false,
            stamps,
            next: Cell::new(0),
            open: Cell::new(0),
            entries: RefCell::new(Vec::new()),
        }
    }

    /// A profiler that times and lists nothing: for a technique's base technique run many
    /// times inside one of the technique's own scopes (`multipass`).
    pub fn silent() -> Profiler {
        Profiler {
            silent: true,
            stamps: None,
            next: Cell::new(0),
            open: Cell::new(0),
            entries: RefCell::new(Vec::new()),
        }
    }

    /// Forgets the last frame's scopes (the renderer calls this as a frame starts).
    pub fn start_frame(&self) {
        self.next.set(0);
        self.open.set(0);
        self.entries.borrow_mut().clear();
    }

    fn stamp(&self, enc: &mut wgpu::CommandEncoder) -> Option<u32> {
        let s = self.stamps.as_ref()?;
        let i = self.next.get();
        if i >= MAX_TIMESTAMPS {
            return None;
        }
        enc.write_timestamp(&s.set, i);
        self.next.set(i + 1);
        Some(i)
    }

    /// Starts a GPU scope named `name` (a timestamp now, another at [`Profiler::end`]). Past
    /// the budget the scope is recorded without GPU time: a stamp is kept for the end of every
    /// open timed scope (this one and those around it), so none is left without its end.
    pub fn begin(&self, enc: &mut wgpu::CommandEncoder, name: impl Into<String>) -> Scope {
        if self.silent {
            return Scope(usize::MAX);
        }
        let fits = self.next.get() + 2 + self.open.get() <= MAX_TIMESTAMPS;
        let first = fits.then(|| self.stamp(enc)).flatten();
        if first.is_some() {
            self.open.set(self.open.get() + 1);
        }
        let mut e = self.entries.borrow_mut();
        e.push(Entry::Gpu(name.into(), first.map(|b| (b, b))));
        Scope(e.len() - 1)
    }

    /// Ends a scope begun with [`Profiler::begin`].
    pub fn end(&self, enc: &mut wgpu::CommandEncoder, scope: Scope) {
        let timed = matches!(
            self.entries.borrow().get(scope.0),
            Some(Entry::Gpu(_, Some(_)))
        );
        if !timed {
            return;
        }
        let end = self.stamp(enc);
        self.open.set(self.open.get().saturating_sub(1));
        if let Some(Entry::Gpu(_, timed)) = self.entries.borrow_mut().get_mut(scope.0) {
            match (end, timed.as_mut()) {
                (Some(e), Some(pair)) => pair.1 = e,
                // Cannot happen (begin keeps the stamp); report the scope untimed if it did.
                _ => *timed = None,
            }
        }
    }

    /// Records a CPU stage that took `ms`.
    pub fn cpu(&self, name: impl Into<String>, ms: f64) {
        if self.silent {
            return;
        }
        self.entries.borrow_mut().push(Entry::Cpu(name.into(), ms));
    }

    /// Times `f` on the CPU as a stage named `name`.
    pub fn time_cpu<R>(&self, name: impl Into<String>, f: impl FnOnce() -> R) -> R {
        let start = Instant::now();
        let r = f();
        self.cpu(name, start.elapsed().as_secs_f64() * 1e3);
        r
    }

    /// Copies this frame's timestamps towards the read-back buffer (after the last scope).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        let (Some(s), n) = (&self.stamps, self.next.get()) else {
            return;
        };
        if n == 0 {
            return;
        }
        enc.resolve_query_set(&s.set, 0..n, &s.resolve, 0);
        enc.copy_buffer_to_buffer(&s.resolve, 0, &s.read, 0, 8 * n as u64);
    }

    /// The frame's stages with their times, once its work (and [`Profiler::resolve`]) has been
    /// submitted. Reads the timestamps back (a wait for the GPU).
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<StageTime>, RenderError> {
        let ticks: Vec<u64> = match &self.stamps {
            Some(s) if self.next.get() > 0 => {
                let bytes = gpu.read_buffer(&s.read)?;
                bytemuck::cast_slice::<u8, u64>(&bytes)[..self.next.get() as usize].to_vec()
            }
            _ => Vec::new(),
        };
        let period = self.stamps.as_ref().map_or(1.0, |s| s.period_ns as f64);
        Ok(self
            .entries
            .borrow()
            .iter()
            .map(|e| match e {
                Entry::Gpu(name, pair) => StageTime {
                    name: name.clone(),
                    gpu_ms: pair.and_then(|(b, e)| {
                        let (t0, t1) = (*ticks.get(b as usize)?, *ticks.get(e as usize)?);
                        (e > b).then(|| t1.saturating_sub(t0) as f64 * period * 1e-6)
                    }),
                    cpu_ms: None,
                },
                Entry::Cpu(name, ms) => StageTime {
                    name: name.clone(),
                    gpu_ms: None,
                    cpu_ms: Some(*ms),
                },
            })
            .collect())
    }
}
