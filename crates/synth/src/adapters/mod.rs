//! Adapters from the project's stage crates to the small traits synthesis uses:
//! [`hand`] (odg-hand → [`crate::Kinematics`] + [`crate::HandGeometry`]) and [`object`]
//! (odg-geom's solid → [`crate::SurfaceQuery`]).
pub mod hand;
pub mod object;
