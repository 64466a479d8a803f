//! Train/test splits (the paper's test split: functional and non-functional categories, seen
//! and unseen, 3 evaluation instances per test category).

use serde::{Deserialize, Serialize};

/// Which set an instance belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// A seen category's instance that training may use.
    Train,
    /// One of the evaluation instances of its category (3 by default); never in training.
    Test,
    /// An unseen category's instance outside the evaluation instances: never in training,
    /// not evaluated by default (available for wider unseen-category evaluation).
    UnseenReserve,
}

impl Split {
    /// Whether training data may contain this instance.
    pub fn is_trainable(self) -> bool {
        self == Split::Train
    }

    /// Lower-case name as serialised (`train`, `test`, `unseen_reserve`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
            Split::UnseenReserve => "unseen_reserve",
        }
    }
}
