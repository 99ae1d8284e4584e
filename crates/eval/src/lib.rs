//! penumbra's evaluation, shared by every command that scores a technique (`compare`,
//! `report`, `tune`, `shimmer`, the benchmarks) and by the tests:
//!
//! - [`session`]: one [`Session`] per scene and view draws the G-buffer once, builds the BVH
//!   once and traces each reference (hard, area, ambient occlusion) once, when first needed,
//!   then scores any number of technique runs against them;
//! - [`compare`]: runs scored per layer as result rows ([`compare::ResultRow`], serialisable)
//!   and the files beside them; [`tune`] (and [`tune_ao`]), [`shimmer`], [`bench`](mod@bench), [`report`] build on it;
//! - [`given`]: visibility given from outside (the references lit by the same lighting pass);
//! - [`taxonomy`]: each pixel's shadow zone for a light (lit, attached, cast, self-shadow,
//!   inner and outer penumbra) by the truth's geometry, for the truth's or a technique's visibility.
//!
//! A technique scored against the truth from code (compiled here, run by the `score-arrays`
//! and `own-technique` examples and the tests, which need a GPU adapter):
//!
//! ```no_run
//! use penumbra_eval::{Session, SessionOptions};
//! use penumbra_render::{Gpu, find_technique};
//!
//! # fn main() -> anyhow::Result<()> {
//! let gpu = Gpu::new()?;
//! let scene = penumbra_scene::load_scene("default")?;
//! let mut session = Session::new(&gpu, &scene, SessionOptions::new(320, 180, 64))?;
//! let info = find_technique("pcf")?;
//! let run = session.run(info, info.params_from(&["radius=3".to_string()])?)?;
//! for (light, s) in run.scores.iter().enumerate() {
//!     println!("light {light}: {} % wrong, MAE {:.4}", s.wrong_pct, s.mae);
//! }
//! # Ok(())
//! # }
//! ```

#![deny(missing_docs)]
pub mod bench;
pub mod bench_frames;
pub mod compare;
pub mod given;
pub mod output;
pub mod outside;
pub mod progress;
pub mod report;
pub mod run;
pub mod session;
pub mod shimmer;
pub mod taxonomy;
pub mod tune;
pub mod tune_ao;

pub use session::{AoSettings, SEED, Session, SessionOptions, Spent, Sweep, TechniqueRun, Traced};
