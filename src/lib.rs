//! # stam: spatio-temporal affordance maps
//!
//! A library for reasoning about *where* in its environment a robot can carry out a task,
//! right now, after Riccio, Capobianco, Hanheide and Nardi, "STAM: A Framework for
//! Spatio-Temporal Affordance Maps".
//!
//! | paper | API |
//! | --- | --- |
//! | E, the environment representation; its areas | [`space::Space`] ([`GridSpace`](space::GridSpace), [`TopoSpace`](space::TopoSpace), [`RoomSpace`](space::RoomSpace)); [`space::AreaId`] |
//! | s_E(t), τ(t) (the e-module) | [`state::WorldState`], [`state::Task`] |
//! | {τ(t)} composed: f^{τ_i}_{E,θ(i)} per task, one A_E | [`tasks::TaskLayers`], [`pipeline::Layer::task`] |
//! | f_{E,θ}: S × T → A_E, an STA | [`affordance::Affordance`], [`affordance::evaluate`] |
//! | θ, the signature; the a-module | the affordance's fields; [`library::Signature`], [`library::Library`] |
//! | A_E^i, A_E | [`map::AreaMap`] |
//! | φ | [`compose::Phi`] |
//! | normalised cost | [`costmap::costmap`] |
//! | m(cost, likelihood, λ) | [`gain::gain_map`] |
//! | B′, β | [`select::select`], [`select::Goal`] |
//! | paths that maximise gain, cropping violating areas | [`plan::AStar`] |
//! | one tick of all of the above | [`pipeline::Stam`] |
//! | s_E(t), τ(t) for every t: tracks, task windows | [`timeline::Timeline`] |
//! | ticks over time, kept maps, stable β, replanning | [`live::Live`] ([`pipeline::Maps`] keeps the maps) |
//! | the loop every door runs: schedule, driving, s_E(t) from the timeline and reported people | [`live::Player`], [`timeline::PeopleTracker`] |
//! | what a run or a tick reports (JSON, Python) | [`report`] |
//! | the topics that bags and the ROS 2 node write | [`formats::topics`] |
//! | robots that share one STAM: who serves which task, goals apart | [`team::Team`], [`team::assign`] |
//! | a robot's live inputs and outputs over ROS 2 | `ros` (the node, transport only: feature `ros2`) |
//!
//! ## Example
//!
//! Follow a person across an open 10 m × 10 m room:
//!
//! ```
//! use stam::prelude::*;
//!
//! let row = ".".repeat(100);
//! let rows: Vec<&str> = (0..100).map(|_| row.as_str()).collect();
//! let grid = GridSpace::from_ascii(&rows, 0.1, Point2::new(0.0, 0.0), ".", "")?;
//! let task = Task::new(TaskKind::Follow, "alice");
//! let alice = Entity::new("alice", EntityKind::Person, Pose2::new(5.0, 5.0, 0.0)); // facing +x
//! let state = WorldState::new(0.0, vec![alice], vec![task.clone()])?;
//!
//! let cost = costmap(&grid, &Inflation::new(0.1, 0.5, 10.0)?);
//! let mut stam = Stam::new(stam::tasks::following_config())?;
//! let robot = Pose2::new(1.0, 5.0, 0.0);
//! let out = stam.tick(&grid, &cost, &state, &task, robot)?;
//! let goal = out.goal.expect("an open room has a good place to stand");
//! // Behind alice (x < 5), at a following distance, facing her.
//! let d = goal.pose.position().dist(Point2::new(5.0, 5.0));
//! assert!(goal.pose.x < 5.0 && (1.0..=2.2).contains(&d), "{goal:?}");
//! assert!(goal.pose.heading.abs() < 0.5);
//! assert!(out.path.is_some());
//! # Ok::<(), stam::Error>(())
//! ```

pub mod affordance;
pub mod compose;
pub mod costmap;
mod error;
pub mod experiment;
pub mod footprint;
pub mod formats;
pub mod gain;
pub mod geom;
pub mod learn;
pub mod library;
pub mod live;
pub mod map;
pub mod movingai;
pub mod pipeline;
pub mod plan;
#[cfg(feature = "render")]
pub mod render;
pub mod report;
#[cfg(feature = "ros2")]
pub mod ros;
pub mod scenes;
pub mod segment;
pub mod select;
pub mod sim;
pub mod space;
pub mod state;
pub mod tasks;
pub mod team;
pub mod temporal;
pub mod timeline;
pub mod world;

pub use error::{Error, ParamError};

/// The names most programs need.
pub mod prelude {
    pub use crate::affordance::{
        Affordance, BearingSector, Context, DistanceBand, KeepAway, PersonalSpace, SemanticLabels,
        Visibility, evaluate,
    };
    pub use crate::compose::Phi;
    pub use crate::costmap::{Inflation, costmap};
    pub use crate::gain::gain_map;
    pub use crate::geom::{Point2, Pose2};
    pub use crate::library::{Library, Signature};
    pub use crate::map::AreaMap;
    pub use crate::pipeline::{self, Config, Layer, Stam};
    pub use crate::plan::{AStar, PlanRequest};
    pub use crate::select::{Criterion, SelectParams, select};
    pub use crate::space::{GridSpace, RoomSpace, Space, TopoSpace};
    pub use crate::state::{Entity, EntityKind, Task, TaskKind, WorldState};
    pub use crate::tasks::{TaskLayer, TaskLayers};
}

/// The README's Rust snippets, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
