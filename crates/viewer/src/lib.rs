//! `penumbra view`: every technique live in a window, its parameters on sliders, its error
//! against the ray-traced truth on screen.
//!
//! The pieces: [`state`] (what is shown, as data the panel edits), [`orbit`] (the camera),
//! [`panel`] and [`viewport`] (the egui user interface: all input goes through egui, so tests
//! drive it with synthetic events), [`viewer`] (one frame: the renderer draws each side, egui
//! paints the canvas), [`truth`] (the reference on a worker thread, scored as `compare` scores)
//! and [`window`] (winit: the canvas on a window's surface, screenshots, `--frames`).

#![deny(missing_docs)]
pub mod orbit;
pub mod paint;
pub mod panel;
pub mod state;
pub mod taxonomy_view;
pub mod truth;
pub mod viewer;
pub mod viewer_truth;
pub mod viewport;
pub mod window;

pub use state::ViewerState;
pub use viewer::Viewer;
pub use viewer_truth::TRUTH_TIMEOUT;
pub use window::{ViewOptions, run};
