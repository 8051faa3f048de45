//! Live over ROS 2 (feature `ros2`): transport and wire conversion only.
//!
//! `stam ros WORLD` ([`node`]) joins a ROS 2 graph through a DDS written in Rust (ros2-client on
//! RustDDS). What it does with what arrives is the library's, as for every other door:
//!
//! - s_E(t) from the world's timeline and the people a tracker reports
//!   ([`crate::timeline::PeopleTracker`], [`crate::formats::people`]), the robot's pose from TF
//!   ([`crate::formats::tf`]), a received map ([`crate::formats::occupancy`]);
//! - the loop ([`crate::live::Player`]);
//! - what goes out ([`crate::formats::topics::TopicTree`], whose sink here is the node's
//!   publishers).

pub mod node;
