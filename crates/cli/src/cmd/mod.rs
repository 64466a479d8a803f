//! One module per subcommand group.
pub mod bench;
pub mod hand;
pub mod metrics;
pub mod objects;
pub mod sim;
