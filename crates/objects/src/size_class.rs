//! Size classes (OpenDexVerse Construction, "Size-based Classification").
//!
//! Per instance the maximum diagonal (the longest distance between two points of the object);
//! per category the standard deviation σ of the diagonals decides 1, 2 or 3 classes. The paper
//! names the three groups (low, moderate, high variance) but not its thresholds; ours follow
//! from one number, the largest diagonal span a single class may cover, `class_span_m`
//! (default 3 cm, about one and a half Shadow Hand fingertip widths: a grasp demonstrated on the
//! representative transfers to the rest of its class by small joint changes). Diagonals spread
//! roughly uniformly over a width of `√12 · σ`, so `k` classes of equal count each span about
//! `√12 · σ / k`; we take the smallest `k` in 1..=3 with that span at most `class_span_m`:
//!
//! - σ ≤ span / √12 (0.866 cm by default): 1 class, `all`;
//! - σ ≤ 2 · span / √12 (1.732 cm): 2 classes, `small` / `large`;
//! - otherwise 3 classes, `small` / `medium` / `large` (capped at 3 as in the paper).
//!
//! Instances are split into classes of equal count by diagonal rank (ties by index), so every
//! category-size pair has instances to demonstrate on and to transfer to.

use serde::{Deserialize, Serialize};

/// A size class within a category.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SizeClass {
    /// The only class of a low-variance category.
    All,
    /// Smallest diagonals.
    Small,
    /// Middle diagonals (3-class categories only).
    Medium,
    /// Largest diagonals.
    Large,
}

impl SizeClass {
    /// The classes of a category with `count` classes, smallest first.
    pub fn classes_for(count: u8) -> &'static [SizeClass] {
        match count {
            1 => &[SizeClass::All],
            2 => &[SizeClass::Small, SizeClass::Large],
            3 => &[SizeClass::Small, SizeClass::Medium, SizeClass::Large],
            _ => panic!("size-class count must be 1, 2 or 3, got {count}"),
        }
    }
    /// Lower-case name (`all`, `small`, `medium`, `large`).
    pub fn as_str(self) -> &'static str {
        match self {
            SizeClass::All => "all",
            SizeClass::Small => "small",
            SizeClass::Medium => "medium",
            SizeClass::Large => "large",
        }
    }
}

/// Settings of the size-class rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClassConfig {
    /// Largest diagonal span one class may cover, metres. Default 0.03.
    pub class_span_m: f64,
}

impl Default for SizeClassConfig {
    fn default() -> Self {
        SizeClassConfig { class_span_m: 0.03 }
    }
}

impl SizeClassConfig {
    /// σ at or below which a category has one class (metres).
    pub fn one_class_max_std_m(&self) -> f64 {
        self.class_span_m / 12f64.sqrt()
    }
    /// σ at or below which a category has at most two classes (metres).
    pub fn two_class_max_std_m(&self) -> f64 {
        2.0 * self.class_span_m / 12f64.sqrt()
    }
}

/// The outcome of the rule for one category.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeClassAssignment {
    /// Population standard deviation of the diagonals, metres.
    pub diagonal_std_m: f64,
    /// Number of classes (1, 2 or 3).
    pub count: u8,
    /// Class per instance, in input order.
    pub classes: Vec<SizeClass>,
}

/// Population standard deviation (0 for fewer than two values).
pub fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// Applies the rule to one category's diagonals (metres). An empty input gives no classes.
pub fn assign_size_classes(diagonals_m: &[f64], config: &SizeClassConfig) -> SizeClassAssignment {
    let sigma = std_dev(diagonals_m);
    let mut count = if sigma <= config.one_class_max_std_m() {
        1
    } else if sigma <= config.two_class_max_std_m() {
        2
    } else {
        3
    };
    // Never more classes than instances.
    count = count.min(diagonals_m.len().max(1) as u8);
    let mut order: Vec<usize> = (0..diagonals_m.len()).collect();
    order.sort_by(|&a, &b| diagonals_m[a].total_cmp(&diagonals_m[b]).then(a.cmp(&b)));
    let names = SizeClass::classes_for(count);
    let n = diagonals_m.len();
    let mut classes = vec![SizeClass::All; n];
    for (rank, &i) in order.iter().enumerate() {
        classes[i] = names[rank * count as usize / n];
    }
    SizeClassAssignment {
        diagonal_std_m: sigma,
        count,
        classes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_are_span_over_root_twelve() {
        let c = SizeClassConfig::default();
        assert!((c.one_class_max_std_m() - 0.0086603).abs() < 1e-6);
        assert!((c.two_class_max_std_m() - 0.0173205).abs() < 1e-6);
    }

    #[test]
    fn constructed_diagonals_give_one_two_and_three_classes() {
        let c = SizeClassConfig::default();
        // 12 values evenly over 2 cm: σ = 0.62 cm -> 1 class.
        let narrow: Vec<f64> = (0..12).map(|i| 0.18 + 0.02 * i as f64 / 11.0).collect();
        let a = assign_size_classes(&narrow, &c);
        assert_eq!(a.count, 1);
        assert!(a.classes.iter().all(|&k| k == SizeClass::All));
        // Evenly over 5 cm: σ = 1.56 cm -> 2 classes, 6 each, split at the median.
        let mid: Vec<f64> = (0..12).map(|i| 0.10 + 0.05 * i as f64 / 11.0).collect();
        let a = assign_size_classes(&mid, &c);
        assert_eq!(a.count, 2, "σ = {}", a.diagonal_std_m);
        assert_eq!(
            a.classes.iter().filter(|&&k| k == SizeClass::Small).count(),
            6
        );
        assert_eq!(a.classes[0], SizeClass::Small);
        assert_eq!(a.classes[11], SizeClass::Large);
        // Evenly over 12 cm: σ = 3.75 cm -> 3 classes, 4 each, ordered by diagonal.
        let wide: Vec<f64> = (0..12)
            .rev()
            .map(|i| 0.08 + 0.12 * i as f64 / 11.0)
            .collect();
        let a = assign_size_classes(&wide, &c);
        assert_eq!(a.count, 3);
        assert_eq!(
            a.classes[0],
            SizeClass::Large,
            "input 0 has the largest diagonal"
        );
        assert_eq!(a.classes[11], SizeClass::Small);
        assert_eq!(
            a.classes
                .iter()
                .filter(|&&k| k == SizeClass::Medium)
                .count(),
            4
        );
    }

    #[test]
    fn threshold_boundary_is_inclusive_and_class_count_is_capped_by_instances() {
        let c = SizeClassConfig { class_span_m: 0.03 };
        // Two values ±s around a mean have σ = s.
        let s = c.one_class_max_std_m();
        assert_eq!(assign_size_classes(&[0.1 - s, 0.1 + s], &c).count, 1);
        assert_eq!(
            assign_size_classes(&[0.1 - 1.01 * s, 0.1 + 1.01 * s], &c).count,
            2
        );
        assert_eq!(
            assign_size_classes(&[0.1, 0.3], &c).count,
            2,
            "two instances cannot make 3 classes"
        );
    }
}
