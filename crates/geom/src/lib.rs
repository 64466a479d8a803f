//! Mesh IO and validation, inside tests and signed distance, sampling, voxels, and the hand-object metrics (penetration depth, intersection volume, contact summary).
