//! PLACEHOLDER — being written.

use super::CategorySpec;

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![]
}
