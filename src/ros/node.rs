//! The live ROS 2 node (feature `ros2`): one participant, the live loop between its inputs and
//! its outputs.
//!
//! | topic | type | QoS | what |
//! | --- | --- | --- | --- |
//! | `--map-topic` (`/map`) in | `nav_msgs/msg/OccupancyGrid` | reliable, transient local | the grid E (replaces the world's; cost map recomputed) |
//! | `--people-topic` (`/people`) in | `people_msgs/msg/People` | best effort (matches reliable publishers too) | people by name; absent after `person_timeout` |
//! | `/tf` in, `/tf_static` in | `tf2_msgs/msg/TFMessage` | best effort; reliable, transient local | the robot's pose: global frame → … → base frame |
//! | `/stam/tasks` in | `std_msgs/msg/String` | reliable | τ(t) in the world's RON syntax; a bad list is logged, the previous one kept |
//! | `/clock` in (`--use-sim-time`) | `rosgraph_msgs/msg/Clock` | best effort | the time |
//! | the `/stam` tree out ([`crate::formats::topics`]) | as there | reliable, transient local, depth 1 | what `stam play --bag` records, on the same changes; A_E, m and A_E^i at most at `grid_rate` |
//! | `--goal-topic` out (off) | `geometry_msgs/msg/PoseStamped` | reliable, volatile | β when it changes, for nav2's `bt_navigator` (`/goal_pose`) |
//!
//! s_E(t) is the world's timeline at t with the people the tracker reported
//! ([`crate::live::Player`], as in `stam play` and Python): places as task targets, fixed
//! sensors, history and the world's own tracks behave the same through every door.
//!
//! On the wall clock a tick runs when people arrive (at most twice per `rate` period) and at
//! `rate` otherwise. With `--use-sim-time` the ticks follow `/clock`, as a ROS timer does: a
//! tick when the simulated time has moved on by a period since the last one, with what arrived
//! before that clock message. Between ticks the node sleeps in `poll`, so it costs nothing when
//! nothing happens.

use crate::costmap::costmap;
use crate::formats::msg::{self, Clock, CostmapFilterInfo, OccupancyGrid, People, StringMsg, TfMessage};
use crate::formats::occupancy::grid_from_msg;
use crate::formats::people::sightings;
use crate::formats::tf::TfBuffer;
use crate::formats::topics::{Sink, TopicTree};
use crate::live::{PlayOptions, Player, RobotMode, Step};
use crate::space::{GridSpace, Space};
use crate::tasks::TaskLayers;
use crate::timeline::{PeopleTracker, Sighting, TaskWindow};
use crate::world::{Built, World};
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    Subscription,
    qos::{Durability, History, WhenFull},
};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime};

/// Errors that end the node (bad input on the wire never does: it is logged and skipped).
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// DDS could not be set up (participant, topic, reader or writer).
    #[error("ROS 2: {0}")]
    Dds(String),
    /// A parameter out of range, or a topic or node name ROS does not accept.
    #[error("{0}")]
    Parameter(String),
    /// The live loop failed.
    #[error(transparent)]
    Stam(#[from] crate::Error),
}

fn dds(e: impl std::fmt::Debug) -> RosError {
    RosError::Dds(format!("{e:?}"))
}

/// How the node runs.
#[derive(Debug, Clone)]
pub struct NodeParams {
    /// The node's name (`stam`).
    pub name: String,
    /// Ticks per second when no people arrive.
    pub rate: f64,
    /// The DDS domain (`ROS_DOMAIN_ID`).
    pub domain: u16,
    /// The map topic.
    pub map_topic: String,
    /// The people topic.
    pub people_topic: String,
    /// The frame of the map and of everything published.
    pub global_frame: String,
    /// The robot's frame.
    pub base_frame: String,
    /// Where β goes when it changes (`/goal_pose` for nav2), if anywhere.
    pub goal_topic: Option<String>,
    /// Stop after this long, seconds.
    pub duration: Option<f64>,
    /// Take the time from `/clock`.
    pub use_sim_time: bool,
    /// A person not reported for this long is absent, seconds.
    pub person_timeout: f64,
    /// Publish every A_E^i too (one grid per layer and tick it changes).
    pub layers: bool,
    /// The full-size maps (A_E, m, each A_E^i) go out at most this often, per second, when they
    /// change; β, the path, the robot and the keepout mask follow every tick.
    pub grid_rate: f64,
    /// The loop's options: δ, the horizon and the robot's speed for it. The robot does not
    /// drive here (its pose comes from TF): the mode is [`RobotMode::Fixed`].
    pub play: PlayOptions,
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            name: "stam".into(),
            rate: 10.0,
            domain: 0,
            map_topic: "/map".into(),
            people_topic: "/people".into(),
            global_frame: "map".into(),
            base_frame: "base_link".into(),
            goal_topic: None,
            duration: None,
            use_sim_time: false,
            person_timeout: 1.0,
            layers: false,
            grid_rate: 1.0,
            play: PlayOptions { mode: RobotMode::Fixed, ..PlayOptions::default() },
        }
    }
}

/// Largest tick rate, Hz.
pub const MAX_RATE: f64 = 1000.0;
/// Longest `--duration`, seconds (a year).
pub const MAX_DURATION: f64 = 365.0 * 86_400.0;

impl NodeParams {
    /// Checks the numbers and the names.
    pub fn validate(&self) -> Result<(), RosError> {
        let bad = |m: String| Err(RosError::Parameter(m));
        if !(self.rate.is_finite() && self.rate > 0.0 && self.rate <= MAX_RATE) {
            return bad(format!("rate must be in (0, {MAX_RATE}] ticks per second, got {}", self.rate));
        }
        if !(self.grid_rate.is_finite() && self.grid_rate > 0.0 && self.grid_rate <= MAX_RATE) {
            return bad(format!(
                "grid rate must be in (0, {MAX_RATE}] grids per second, got {}",
                self.grid_rate
            ));
        }
        if let Some(d) = self.duration
            && !(d.is_finite() && (0.0..=MAX_DURATION).contains(&d))
        {
            return bad(format!("duration must be in [0, {MAX_DURATION}] seconds, got {d}"));
        }
        if !(self.person_timeout.is_finite() && self.person_timeout > 0.0) {
            return bad(format!(
                "person timeout must be finite and > 0 seconds, got {}",
                self.person_timeout
            ));
        }
        if self.domain > 232 {
            return bad(format!("ROS domain id must be in 0..=232, got {}", self.domain));
        }
        for t in
            [Some(&self.map_topic), Some(&self.people_topic), self.goal_topic.as_ref()].into_iter().flatten()
        {
            Name::parse(t).map_err(|e| RosError::Parameter(format!("topic '{t}': {e:?}")))?;
        }
        NodeName::new("/", &self.name)
            .map_err(|e| RosError::Parameter(format!("node name '{}': {e:?}", self.name)))?;
        if self.play.mode != RobotMode::Fixed {
            return bad("the node's robot drives under its own stack: the mode must be Fixed".into());
        }
        self.play.live_params().map(|_| ()).map_err(|e| RosError::Parameter(e.to_string()))
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    /// Ticks run.
    pub ticks: usize,
    /// Ticks with a goal.
    pub goals: usize,
    /// Times β changed.
    pub goal_changes: usize,
    /// Messages skipped as bad (logged).
    pub skipped: usize,
    /// Maps received.
    pub maps: usize,
}

fn qos_latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

fn qos_best_effort() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

fn qos_reliable() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Publishers created on first use, one per topic.
struct Outputs<T: serde::Serialize> {
    publishers: HashMap<String, Publisher<T>>,
    type_name: (&'static str, &'static str),
}

impl<T: serde::Serialize + std::fmt::Debug> Outputs<T> {
    fn new(package: &'static str, name: &'static str) -> Self {
        Self { publishers: HashMap::new(), type_name: (package, name) }
    }
    fn publish(&mut self, node: &mut Node, topic: &str, qos: &QosProfile, m: T) -> Result<(), String> {
        if !self.publishers.contains_key(topic) {
            let name = Name::parse(topic).map_err(|e| format!("topic '{topic}': {e:?}"))?;
            let t = node
                .create_topic(&name, MessageTypeName::new(self.type_name.0, self.type_name.1), qos)
                .map_err(|e| format!("topic '{topic}': {e:?}"))?;
            let p =
                node.create_publisher::<T>(&t, None).map_err(|e| format!("publisher '{topic}': {e:?}"))?;
            self.publishers.insert(topic.to_string(), p);
        }
        match self.publishers.get(topic) {
            Some(p) => p.publish(m).map_err(|e| format!("publish '{topic}': {e:?}")),
            None => Ok(()),
        }
    }
}

fn subscribe<T: 'static>(
    node: &mut Node,
    topic: &str,
    package: &str,
    name: &str,
    qos: &QosProfile,
) -> Result<Subscription<T>, RosError> {
    let n = Name::parse(topic).map_err(|e| RosError::Parameter(format!("topic '{topic}': {e:?}")))?;
    let t = node.create_topic(&n, MessageTypeName::new(package, name), qos).map_err(dds)?;
    node.create_subscription::<T>(&t, None).map_err(dds)
}

/// Everything the node received and keeps between ticks.
struct Received {
    tf: TfBuffer,
    /// People seen since the last tick, with when they arrived (none: on sim time before the
    /// first `/clock`, when the clock starts).
    people: Vec<(Sighting, Option<f64>)>,
    /// Tasks received on `/stam/tasks`, to hand to the player.
    new_tasks: Option<(Vec<TaskWindow>, TaskLayers)>,
    new_map: Option<GridSpace>,
    clock: Option<f64>,
    /// A `/clock` message arrived since the last tick.
    clock_arrived: bool,
    people_arrived: bool,
}

/// The time: `/clock` with sim time, else the wall clock, seconds.
fn now(p: &NodeParams, r: &Received) -> f64 {
    if p.use_sim_time {
        r.clock.unwrap_or(0.0)
    } else {
        SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
    }
}

/// Runs the node until `stop` is set or the duration ends. `on_tick` sees every step (for
/// `--json`); `log` every line the node has to say (stderr in the CLI).
pub fn run(
    world: &World,
    p: &NodeParams,
    stop: &AtomicBool,
    on_tick: &mut dyn FnMut(&Step),
    log: &mut dyn FnMut(&str),
) -> Result<Summary, RosError> {
    p.validate()?;
    let ctx = Context::with_options(ContextOptions::new().domain_id(p.domain)).map_err(dds)?;
    let name = NodeName::new("/", &p.name).map_err(|e| RosError::Parameter(format!("{e:?}")))?;
    let mut node = ctx.new_node(name, NodeOptions::new().enable_rosout(false)).map_err(dds)?;
    let mut inputs = Inputs {
        map: subscribe(&mut node, &p.map_topic, "nav_msgs", "OccupancyGrid", &qos_latched())?,
        people: subscribe(&mut node, &p.people_topic, "people_msgs", "People", &qos_best_effort())?,
        tf: subscribe(&mut node, "/tf", "tf2_msgs", "TFMessage", &qos_best_effort())?,
        tf_static: subscribe(
            &mut node,
            "/tf_static",
            "tf2_msgs",
            "TFMessage",
            &qos_latched().history(History::KeepLast { depth: 100 }),
        )?,
        tasks: subscribe(&mut node, "/stam/tasks", "std_msgs", "String", &qos_reliable())?,
        clock: subscribe(&mut node, "/clock", "rosgraph_msgs", "Clock", &qos_best_effort())?,
    };
    let mut poll = Poll::new().map_err(dds)?;
    inputs.register(&poll)?;
    let mut out = Publishers::new();
    let mut received = Received {
        tf: TfBuffer::new(),
        people: Vec::new(),
        new_tasks: None,
        new_map: None,
        clock: None,
        clock_arrived: false,
        people_arrived: false,
    };
    let mut summary = Summary::default();
    let started = Instant::now();
    let period = Duration::from_secs_f64(1.0 / p.rate);
    let mut current: Option<(GridSpace, Vec<f32>)> = match &world.spaces[0].1 {
        Built::Grid(g) => Some(((**g).clone(), world.spaces[0].2.to_vec())),
        _ => {
            log(&format!(
                "world's first space '{}' is not a grid: waiting for {}",
                world.spaces[0].0, p.map_topic
            ));
            None
        }
    };
    // What outlives a map: the tasks received, the people seen, where the robot was.
    let mut tasks: Option<(Vec<TaskWindow>, TaskLayers)> = None;
    let mut people = PeopleTracker::seeded(p.person_timeout, &world.timeline.entities_at_rest());
    let mut robot = world.robot;
    let mut events = Events::with_capacity(16);
    let mut warned: HashMap<String, Instant> = HashMap::new();
    // A line at most every 5 s per kind of trouble.
    let mut warn = |key: &str, text: String, log: &mut dyn FnMut(&str)| {
        if warned.get(key).is_none_or(|t| t.elapsed() > Duration::from_secs(5)) {
            warned.insert(key.to_string(), Instant::now());
            log(&text);
        }
    };
    let over = |started: &Instant| p.duration.is_some_and(|d| started.elapsed().as_secs_f64() >= d);
    'maps: loop {
        // Wait for a grid if the world has none.
        while current.is_none() {
            if stop.load(Ordering::Relaxed) || over(&started) {
                return Ok(summary);
            }
            poll.poll(&mut events, Some(Duration::from_millis(100))).map_err(dds)?;
            inputs.drain(world, p, &mut received, &mut summary, log);
            if let Some(g) = received.new_map.take() {
                let cost = costmap(&g, &world.inflation).to_vec();
                current = Some((g, cost));
            }
        }
        let Some((grid, cost)) = current.as_ref() else { continue };
        let mut tree = TopicTree::new(p.global_frame.clone(), p.layers).with_grid_period(1.0 / p.grid_rate);
        if let Err(e) = tree.map(&mut out.on(&mut node, log), now(p, &received), grid, cost) {
            match e {}
        }
        let mut player = Player::new(
            grid,
            cost,
            world.task_layers.clone(),
            world.timeline.clone(),
            &p.play,
            1.0 / p.rate,
            robot,
        )?
        .with_robot_radius(world.footprint.circumscribed_radius)
        .with_people(std::mem::replace(&mut people, PeopleTracker::new(p.person_timeout)));
        if let Some((windows, layers)) = tasks.clone() {
            player.set_tasks(windows, layers)?;
        }
        let mut first = true;
        let (mut last_tick, mut last_sim): (Option<Instant>, Option<f64>) = (None, None);
        loop {
            if stop.load(Ordering::Relaxed) || over(&started) {
                return Ok(summary);
            }
            // Sleep until the next tick is due, or something arrives.
            let due = last_tick.map_or(Duration::ZERO, |l| period.saturating_sub(l.elapsed()));
            poll.poll(&mut events, Some(due.min(Duration::from_millis(100)))).map_err(dds)?;
            inputs.drain(world, p, &mut received, &mut summary, log);
            if !(p.use_sim_time && received.clock.is_none()) {
                let t = now(p, &received);
                for (s, at) in received.people.drain(..) {
                    player.report(s, at.unwrap_or(t));
                }
            }
            if let Some(g) = received.new_map.take() {
                robot = player.robot();
                people = player.into_people();
                let cost = costmap(&g, &world.inflation).to_vec();
                current = Some((g, cost));
                continue 'maps;
            }
            if let Some((windows, layers)) = received.new_tasks.take() {
                player.set_tasks(windows.clone(), layers.clone())?;
                tasks = Some((windows, layers));
                first = true;
            }
            let t = now(p, &received);
            // The simulated clock jumped back (a looped bag): as ROS does, start afresh, with
            // the loop, its kept maps and the people seen.
            if p.use_sim_time
                && let Some(l) = last_sim
                && t < l - 1e-9
            {
                log(&format!(
                    "/clock jumped back from {l:.3} to {t:.3} s: the loop and the people start afresh"
                ));
                robot = player.robot();
                people = PeopleTracker::seeded(p.person_timeout, &world.timeline.entities_at_rest());
                received.clock_arrived = true;
                continue 'maps;
            }
            let due = if p.use_sim_time {
                // As a ROS timer on sim time: a period of simulated time since the last tick.
                let moved = last_sim.is_none_or(|l| t >= l + 1.0 / p.rate - 1e-9);
                std::mem::take(&mut received.clock_arrived) && moved
            } else {
                let elapsed = last_tick.map_or(Duration::MAX, |l| l.elapsed());
                (received.people_arrived && elapsed >= period / 2) || elapsed >= period
            };
            if !due {
                continue;
            }
            received.people_arrived = false;
            last_tick = Some(Instant::now());
            last_sim = Some(t);
            match received.tf.lookup(&p.global_frame, &p.base_frame) {
                Ok(pose) => player.set_robot(pose),
                Err(e) => {
                    let at = player.robot();
                    warn("tf", format!("robot pose: {e}; using ({:.2}, {:.2})", at.x, at.y), log)
                }
            }
            let at = player.robot();
            if grid.locate(at.position()).is_none() {
                warn("off-map", format!("robot at ({:.2}, {:.2}) is off the map", at.x, at.y), log);
            }
            // β goes out to the navigator the moment it is chosen; the tree follows the tick.
            let step = {
                let (node, goals) = (&mut node, &mut out.poses);
                let mut send = |goal: &Result<crate::select::Goal, crate::select::NoGoal>, changed: bool| {
                    if let (Ok(g), Some(topic), true) = (goal, &p.goal_topic, changed || first) {
                        let m = msg::pose_stamped(g.pose, t, &p.global_frame);
                        if let Err(e) = goals.publish(node, topic, &qos_reliable(), m) {
                            log(&e);
                        }
                    }
                };
                match player.step_with(t, &mut send) {
                    Ok(s) => s,
                    Err(crate::Error::Timeline(e)) => {
                        warn("state", format!("world state at t = {t:.3}: {e}"), log);
                        continue;
                    }
                    Err(e) => return Err(e.into()),
                }
            };
            summary.ticks += 1;
            summary.goals += usize::from(step.tick.goal.is_ok());
            summary.goal_changes += usize::from(step.tick.goal_changed && step.tick.goal.is_ok());
            on_tick(&step);
            if let Err(e) = tree.tick(&mut out.on(&mut node, log), grid, &step.frame(player.live())) {
                match e {}
            }
            first = false;
        }
    }
}

/// The node's publishers, created on first use, one per topic.
struct Publishers {
    grids: Outputs<OccupancyGrid>,
    poses: Outputs<msg::PoseStamped>,
    paths: Outputs<msg::Path>,
    infos: Outputs<CostmapFilterInfo>,
}

impl Publishers {
    fn new() -> Self {
        Self {
            grids: Outputs::new("nav_msgs", "OccupancyGrid"),
            poses: Outputs::new("geometry_msgs", "PoseStamped"),
            paths: Outputs::new("nav_msgs", "Path"),
            infos: Outputs::new("nav2_msgs", "CostmapFilterInfo"),
        }
    }
    /// The publishers as the topic tree's sink on `node`, every failure logged.
    fn on<'s>(&'s mut self, node: &'s mut Node, log: &'s mut dyn FnMut(&str)) -> OnNode<'s> {
        OnNode { out: self, node, log }
    }
}

/// The topic tree's sink: each message published latched (reliable, transient local, depth 1).
struct OnNode<'s> {
    out: &'s mut Publishers,
    node: &'s mut Node,
    log: &'s mut dyn FnMut(&str),
}

impl OnNode<'_> {
    fn report(&mut self, r: Result<(), String>) -> Result<(), std::convert::Infallible> {
        if let Err(e) = r {
            (self.log)(&e);
        }
        Ok(())
    }
}

impl Sink for OnNode<'_> {
    type Error = std::convert::Infallible;
    fn grid(&mut self, topic: &str, m: OccupancyGrid) -> Result<(), Self::Error> {
        let r = self.out.grids.publish(self.node, topic, &qos_latched(), m);
        self.report(r)
    }
    fn pose(&mut self, topic: &str, m: msg::PoseStamped) -> Result<(), Self::Error> {
        let r = self.out.poses.publish(self.node, topic, &qos_latched(), m);
        self.report(r)
    }
    fn path(&mut self, topic: &str, m: msg::Path) -> Result<(), Self::Error> {
        let r = self.out.paths.publish(self.node, topic, &qos_latched(), m);
        self.report(r)
    }
    fn filter_info(&mut self, topic: &str, m: CostmapFilterInfo) -> Result<(), Self::Error> {
        let r = self.out.infos.publish(self.node, topic, &qos_latched(), m);
        self.report(r)
    }
}

/// The node's subscriptions.
struct Inputs {
    map: Subscription<OccupancyGrid>,
    people: Subscription<People>,
    tf: Subscription<TfMessage>,
    tf_static: Subscription<TfMessage>,
    tasks: Subscription<StringMsg>,
    clock: Subscription<Clock>,
}

impl Inputs {
    /// Every subscription wakes `poll`.
    fn register(&mut self, poll: &Poll) -> Result<(), RosError> {
        use ros2_client::dds::rustdds::mio1::event::Source;
        let sources: [&mut dyn Source; 6] = [
            &mut self.map,
            &mut self.people,
            &mut self.tf,
            &mut self.tf_static,
            &mut self.tasks,
            &mut self.clock,
        ];
        for (k, s) in sources.into_iter().enumerate() {
            poll.registry().register(s, Token(k), Interest::READABLE).map_err(dds)?;
        }
        Ok(())
    }

    /// Drains every subscription (edge-triggered polling: all that arrived).
    fn drain(
        &self,
        world: &World,
        p: &NodeParams,
        r: &mut Received,
        summary: &mut Summary,
        log: &mut dyn FnMut(&str),
    ) {
        let Inputs { map, people, tf, tf_static, tasks, clock } = self;
        fn skip(summary: &mut Summary, log: &mut dyn FnMut(&str), text: String) {
            summary.skipped += 1;
            log(&text);
        }
        loop {
            match map.take() {
                Ok(Some((m, _))) => match grid_from_msg(&m, world_unknown(world)) {
                    Ok(g) => {
                        summary.maps += 1;
                        log(&format!(
                            "map {} × {} at {} m from {}",
                            g.width(),
                            g.height(),
                            g.resolution(),
                            p.map_topic
                        ));
                        r.new_map = Some(g);
                    }
                    Err(e) => skip(summary, log, format!("{}: {e}; map skipped", p.map_topic)),
                },
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("{}: {e:?}", p.map_topic));
                    break;
                }
            }
        }
        for sub in [tf_static, tf] {
            loop {
                match sub.take() {
                    Ok(Some((m, _))) => {
                        for f in r.tf.insert(&m) {
                            skip(
                                summary,
                                log,
                                format!("tf: transform of '{f}' skipped (not finite, or its own parent)"),
                            );
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        skip(summary, log, format!("tf: {e:?}"));
                        break;
                    }
                }
            }
        }
        loop {
            match clock.take() {
                Ok(Some((m, _))) => {
                    r.clock = Some(m.clock.seconds());
                    r.clock_arrived = true;
                }
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("/clock: {e:?}"));
                    break;
                }
            }
        }
        loop {
            match people.take() {
                Ok(Some((m, _))) => {
                    let t = if p.use_sim_time { r.clock } else { Some(now(p, r)) };
                    let (seen, skipped) = sightings(&m, &r.tf, &p.global_frame);
                    for why in skipped {
                        skip(summary, log, format!("{}: {why}", p.people_topic));
                    }
                    r.people.extend(seen.into_iter().map(|s| (s, t)));
                    r.people_arrived = true;
                }
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("{}: {e:?}", p.people_topic));
                    break;
                }
            }
        }
        loop {
            match tasks.take() {
                Ok(Some((m, _))) => match world.parse_tasks(&m.data, "/stam/tasks") {
                    Ok((windows, layers)) => {
                        let ids: Vec<String> = windows.iter().map(|w| w.task.id()).collect();
                        log(&format!(
                            "/stam/tasks: now {}",
                            if ids.is_empty() { "none".into() } else { ids.join(", ") }
                        ));
                        r.new_tasks = Some((windows, layers));
                    }
                    Err(e) => skip(summary, log, format!("{e}; the previous tasks stay")),
                },
                Ok(None) => break,
                Err(e) => {
                    skip(summary, log, format!("/stam/tasks: {e:?}"));
                    break;
                }
            }
        }
    }
}

fn world_unknown(world: &World) -> crate::space::UnknownPolicy {
    match &world.spaces[0].1 {
        Built::Grid(g) => g.unknown_policy(),
        _ => crate::space::UnknownPolicy::default(),
    }
}
