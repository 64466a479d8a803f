//! Adam (Kingma & Ba) with one learning rate per coordinate.

use super::parametrization::CONFIG_DIM;

/// Adam state for the 28-D configuration.
#[derive(Clone, Debug)]
pub struct Adam {
    m: [f64; CONFIG_DIM],
    v: [f64; CONFIG_DIM],
    steps: i32,
    beta1: f64,
    beta2: f64,
}

/// Added to `√v̂` (the usual 1e-8).
pub const ADAM_EPS: f64 = 1e-8;

impl Adam {
    /// Fresh state with moment decays `beta1`, `beta2`.
    pub fn new(beta1: f64, beta2: f64) -> Self {
        Adam {
            m: [0.0; CONFIG_DIM],
            v: [0.0; CONFIG_DIM],
            steps: 0,
            beta1,
            beta2,
        }
    }

    /// One step `x ← x − lr_k m̂_k / (√v̂_k + ε)` for gradient `g`.
    pub fn step(
        &mut self,
        x: &mut [f64; CONFIG_DIM],
        g: &[f64; CONFIG_DIM],
        lr: &[f64; CONFIG_DIM],
    ) {
        self.steps += 1;
        let c1 = 1.0 - self.beta1.powi(self.steps);
        let c2 = 1.0 - self.beta2.powi(self.steps);
        for k in 0..CONFIG_DIM {
            self.m[k] = self.beta1 * self.m[k] + (1.0 - self.beta1) * g[k];
            self.v[k] = self.beta2 * self.v[k] + (1.0 - self.beta2) * g[k] * g[k];
            let mh = self.m[k] / c1;
            let vh = self.v[k] / c2;
            x[k] -= lr[k] * mh / (vh.sqrt() + ADAM_EPS);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adam_minimises_a_badly_scaled_quadratic() {
        let scale: [f64; CONFIG_DIM] = std::array::from_fn(|k| 10f64.powi((k % 5) as i32 - 2));
        let mut x = [1.0; CONFIG_DIM];
        let mut adam = Adam::new(0.9, 0.999);
        let lr = [0.05; CONFIG_DIM];
        for _ in 0..500 {
            let g: [f64; CONFIG_DIM] = std::array::from_fn(|k| 2.0 * scale[k] * x[k]);
            adam.step(&mut x, &g, &lr);
        }
        for (k, v) in x.iter().enumerate() {
            assert!(
                v.abs() < 0.05,
                "coordinate {k} (scale {}) ended at {v}",
                scale[k]
            );
        }
    }
}
