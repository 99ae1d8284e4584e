//! The techniques scored against the ray-traced reference, in process: one GPU and one
//! session per scene (its G-buffer drawn once, its references traced once) shared by every
//! test of this binary.

mod ambient;
mod common;
mod contact;
mod map_family;
mod outside;
mod partitioned;
mod ray_traced;
mod references;
mod report;
mod silhouettes;
mod soft;
mod stencil;
mod virtual_maps;
