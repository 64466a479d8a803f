//! MJCF hand loading, forward kinematics with analytic Jacobians, link meshes, surface and contact-candidate points, collision spheres.
