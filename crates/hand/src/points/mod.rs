//! Point sets on the hand: dense surface points, contact candidates, collision spheres.
