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
    /// One of the paper's real-robot objects (its "Real-World Experiments"): never in training,
    /// not in the test split, evaluated by `eval --split reserve`.
    Reserve,
}

impl Split {
    /// Whether training data may contain this instance.
    pub fn is_trainable(self) -> bool {
        self == Split::Train
    }

    /// Lower-case name as serialised (`train`, `test`, `unseen_reserve`, `reserve`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
            Split::UnseenReserve => "unseen_reserve",
            Split::Reserve => "reserve",
        }
    }
}

/// The paper's test set (appendix, "Test set composition", Table `tab:test_split`): 81
/// categories, 3 instances each, in our category names (`scissor` is `scissors`, `toy
/// animals` is `toy_animal`, `tissue` the packet, not the `tissue_box`).
pub mod paper {
    /// Functional, seen (25).
    pub const FUNCTIONAL_SEEN: [&str; 25] = [
        "bottle",
        "dish",
        "bowl",
        "facial_cream",
        "brush",
        "camera",
        "hair_dryer",
        "can",
        "hammer",
        "hand_cream",
        "remote_control",
        "knife",
        "rubik_cube",
        "lipstick",
        "scissors",
        "mouse",
        "shampoo",
        "mug",
        "shoe",
        "table_tennis_bat",
        "tape_measure",
        "wallet",
        "teapot",
        "toothbrush",
        "toothpaste",
    ];
    /// Functional, unseen (5).
    pub const FUNCTIONAL_UNSEEN: [&str; 5] = ["spoon", "cup", "dumbbell", "spanner", "whistle"];
    /// Non-functional, seen (46).
    pub const NON_FUNCTIONAL_SEEN: [&str; 46] = [
        "banana",
        "bread",
        "ball",
        "cake",
        "belt",
        "calculator",
        "book",
        "candy",
        "box",
        "carrot",
        "corn",
        "flower_pot",
        "glasses_case",
        "donut",
        "hamburger",
        "egg",
        "handbag",
        "egg_tart",
        "hot_dog",
        "keyboard",
        "onion",
        "lemon",
        "orange",
        "mango",
        "peach",
        "mangosteen",
        "pear",
        "medicine_bottle",
        "pie",
        "pitaya",
        "soap",
        "pizza",
        "sweet_potato",
        "pomegranate",
        "timer",
        "power_strip",
        "tissue",
        "sausage",
        "tomato",
        "toy_boat",
        "toy_train",
        "toy_bus",
        "toy_truck",
        "toy_car",
        "toy_motorcycle",
        "toy_plane",
    ];
    /// Non-functional, unseen (5).
    pub const NON_FUNCTIONAL_UNSEEN: [&str; 5] =
        ["toy_animal", "chili", "chicken_leg", "umbrella", "frisbee"];
    /// The real-robot objects that are categories of their own (the paper's unseen real-world
    /// objects): every instance is [`super::Split::Reserve`] or
    /// [`super::Split::UnseenReserve`], none trains or is tested.
    pub const REAL_ROBOT_CATEGORIES: [&str; 5] = [
        "rice_paddle",
        "dustpan",
        "bouquet",
        "pitcher",
        "small_bucket",
    ];
    /// The real-robot objects that belong to test categories (the paper's seen real-world
    /// objects): one instance of each category is held out as [`super::Split::Reserve`].
    pub const REAL_ROBOT_IN_TEST_CATEGORIES: [&str; 5] =
        ["bottle", "umbrella", "shampoo", "hammer", "brush"];
}

/// What the benchmark does with a category's instances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BenchmarkRole {
    /// One of the paper's 81 test categories: 3 test instances; with `real_robot`, one more
    /// instance in the reserve split.
    Test { real_robot: bool },
    /// In the pool for training variety (the paper's pool has 105 categories, 81 tested), no
    /// test instances.
    TrainOnly,
    /// A real-robot object category: 3 reserve instances, the rest unseen reserve.
    RealRobot,
}

/// The role of category `name` (see [`paper`]).
pub fn benchmark_role(name: &str) -> BenchmarkRole {
    let in_list = |l: &[&str]| l.contains(&name);
    if in_list(&paper::REAL_ROBOT_CATEGORIES) {
        BenchmarkRole::RealRobot
    } else if in_list(&paper::FUNCTIONAL_SEEN)
        || in_list(&paper::FUNCTIONAL_UNSEEN)
        || in_list(&paper::NON_FUNCTIONAL_SEEN)
        || in_list(&paper::NON_FUNCTIONAL_UNSEEN)
    {
        BenchmarkRole::Test {
            real_robot: in_list(&paper::REAL_ROBOT_IN_TEST_CATEGORIES),
        }
    } else {
        BenchmarkRole::TrainOnly
    }
}
