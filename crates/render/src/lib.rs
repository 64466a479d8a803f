//! # odg-render
//!
//! A deterministic software rasteriser for the dataset's RGB views: orthographic camera,
//! z-buffer, Lambert + ambient shading of flat per-face colours (an object's part colours,
//! one colour for the hand), ordered-grid supersampling for anti-aliasing, PNG output.
//!
//! Why not MuJoCo's renderer: it needs an OpenGL context (EGL/OSMesa) that CI machines and
//! containers often lack, and GL drivers differ in rasterisation rules; this rasteriser runs
//! anywhere in f64 arithmetic, one pixel order, so the same scene gives the same bytes on
//! every machine.
//!
//! Where to start: [`ColouredMesh`] → [`views::object_view`] / [`views::grasp_view`] (the
//! paper's three object-only views front/side/top and three grasp views palm/back/finger) or
//! [`render`] with your own [`Camera`]; [`Image::to_png`].

pub mod error;
pub mod image;
pub mod raster;
pub mod views;

pub use error::RenderError;
pub use image::Image;
pub use raster::{Camera, ColouredMesh, RenderConfig, render};
pub use views::{GraspFrame, GraspView, ObjectView, grasp_view, object_view};
