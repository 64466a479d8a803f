//! OpenDex-Scale grasp synthesis: energy-based optimisation of [p, r6d, q] with analytic gradients, filtering by simulation.
