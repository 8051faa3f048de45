//! Gain-maximising paths: one A* over any [`Space`].
//!
//! A path from the robot to the goal minimises
//!
//! Σ over steps  length · (1 + w·(1 − gain(to)) + edge_cost)
//!
//! so with all gains 1 and no edge costs it is the shortest path, and lowering the gain of an
//! area makes crossing it dearer by up to a factor (1 + w). Every step costs at least its
//! length, so the space's metric [`Space::heuristic`] (octile on grids) stays admissible and A*
//! returns an optimal path. Areas marked `blocked` (lethal, or cropped out by a constraint
//! affordance) are never entered; the start may be blocked (a robot that starts inside the
//! inflation zone can still leave it).
//!
//! [`AStar`] keeps its scratch arrays between queries and resets them with a generation
//! counter, so a query touches only the areas it visits.
//!
//! **Corridors** ([`Space::is_corridor`]: areas with exactly two moves, such as a maze's
//! passages or a doorway) are walked, not queued. Reaching a corridor area with a better g, the
//! search follows the corridor in place while g keeps improving, and queues only the area where
//! it ends (a junction, or the goal). A corridor area can only pass g on to its other end, so
//! this is A* on the graph with corridors contracted to edges, whose optimal paths are the same.
//! A property test holds the costs to those of plain A* on maze-like grids.

use crate::space::{AreaId, Space, Step};

mod lifelong;
mod table;

use table::AreaTable;

pub use lifelong::Lifelong;

/// What to plan.
#[derive(Debug, Clone, Copy)]
pub struct PlanRequest<'a> {
    /// Start area.
    pub start: AreaId,
    /// Goal area.
    pub goal: AreaId,
    /// Gain of each area in [0, 1]; `None` is gain 1 everywhere (shortest path).
    pub gain: Option<&'a [f32]>,
    /// Areas never to enter.
    pub blocked: Option<&'a [bool]>,
    /// Weight w of lost gain (≥ 0).
    pub gain_weight: f64,
    /// A known bound on the gain outside a disc, for a tighter heuristic (see [`GainBound`]);
    /// used on grids only.
    pub gain_bound: Option<GainBound>,
}

/// "Outside this disc no area's gain exceeds `max_gain`": true of a gain map whose A_E is 0
/// outside the region of interest, where m = λ(1 − cost) ≤ λ. Then every step that ends
/// outside the disc costs at least length · (1 + w·(1 − max_gain)), and A* adds
/// w·(1 − max_gain) times the distance to the disc (widened by two diagonal steps, so that the
/// sum stays consistent) to the space's heuristic. The path's cost is unchanged; far fewer
/// areas are expanded when the robot is far from its goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainBound {
    /// Centre of the disc.
    pub centre: crate::geom::Point2,
    /// Its radius, metres.
    pub radius: f64,
    /// The largest gain of any area whose centre is outside it.
    pub max_gain: f32,
}

impl<'a> PlanRequest<'a> {
    /// The shortest path from `start` to `goal`.
    pub fn shortest(start: AreaId, goal: AreaId) -> Self {
        Self { start, goal, gain: None, blocked: None, gain_weight: 0.0, gain_bound: None }
    }
}

/// A path found by the planner.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Areas from start to goal, both included.
    pub areas: Vec<AreaId>,
    /// Metric length, metres.
    pub length: f64,
    /// The minimised cost.
    pub cost: f64,
    /// Areas expanded by the search.
    pub expanded: usize,
}

impl Path {
    /// Mean of `gain` over the path's areas.
    pub fn mean_gain(&self, gain: &[f32]) -> f64 {
        if self.areas.is_empty() {
            return 0.0;
        }
        self.areas.iter().map(|&a| gain[a] as f64).sum::<f64>() / self.areas.len() as f64
    }
}

/// Requests the planner cannot answer (as opposed to "no path", which is `Ok(None)`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An area id out of range.
    #[error("{what} area {area} is out of range (the space has {len} areas)")]
    BadArea {
        /// "start", "goal" or "source".
        what: &'static str,
        /// The id.
        area: AreaId,
        /// Areas in the space.
        len: usize,
    },
    /// A gain or blocked map of the wrong length.
    #[error("{what} map has {got} values for {len} areas")]
    WrongLength {
        /// Which map.
        what: &'static str,
        /// Its length.
        got: usize,
        /// Areas in the space.
        len: usize,
    },
    /// A gain weight that is negative or not finite.
    #[error("gain weight must be finite and ≥ 0, got {0}")]
    BadWeight(f64),
    /// A space with more areas than the planner indexes (u32).
    #[error("the space has {0} areas; the planner handles at most 4294967295")]
    TooLarge(usize),
}

/// A monotone radix heap over non-negative `f64` keys (Ahuja, Mehlhorn, Orlin, Tarjan 1990).
///
/// A* and Dijkstra with consistent heuristics pop keys in non-decreasing order, which is all a
/// radix heap needs: pushes are O(1) and a pop moves each entry down at most 64 buckets over its
/// life. Non-negative IEEE-754 doubles order like their bit patterns, so the key is `f.to_bits()`.
/// A key a rounding error below the last one popped is raised to it. Entries of equal key come
/// out last-in first-out, which expands the deepest of tied nodes first.
#[derive(Debug, Clone)]
struct RadixHeap {
    /// A fixed array, so that the bucket index (at most 64 by construction) needs no check.
    buckets: Box<[Vec<(u64, u32)>; 65]>,
    last: u64,
    len: usize,
}

impl Default for RadixHeap {
    fn default() -> Self {
        Self { buckets: Box::new(std::array::from_fn(|_| Vec::new())), last: 0, len: 0 }
    }
}

impl RadixHeap {
    fn clear(&mut self) {
        for b in self.buckets.iter_mut() {
            b.clear();
        }
        self.last = 0;
        self.len = 0;
    }

    #[inline]
    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }

    #[inline]
    fn push(&mut self, f: f64, area: u32) {
        let key = f.max(0.0).to_bits().max(self.last);
        let b = self.bucket(key);
        self.buckets[b].push((key, area));
        self.len += 1;
    }

    #[inline]
    fn pop(&mut self) -> Option<u32> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let moved = std::mem::take(&mut self.buckets[i]);
            self.last = moved.iter().map(|e| e.0).min()?;
            for &(k, a) in &moved {
                let b = self.bucket(k);
                self.buckets[b].push((k, a));
            }
            // Keep the emptied bucket's allocation.
            let mut moved = moved;
            moved.clear();
            self.buckets[i] = moved;
        }
        self.len -= 1;
        self.buckets[0].pop().map(|e| e.1)
    }
}

const NONE: u32 = u32::MAX;

/// Per-area search state, kept together so a visit touches one cache line.
#[derive(Debug, Clone, Copy)]
struct Node {
    g: f64,
    parent: u32,
    /// 2·generation when g is valid this query, +1 once the area is closed.
    stamp: u32,
}

/// The nodes of every area, 16 bytes each, packed in one `u128` (g's bits, the parent, the
/// stamp) so that the table can be allocated zeroed: all zeros read as stamp 0, "not reached
/// by any generation". A new table from fresh memory then costs only the pages of the areas a
/// search touches (the kernel maps zero pages lazily), not a write of the whole map (27 MB on
/// 1.7 M cells). Pages of 1024 areas allocated on first write were tried instead: 13 % slower
/// on the MovingAI searches, where one array is not.
#[derive(Debug, Clone, Default)]
struct Nodes(Vec<u128>);

impl Nodes {
    fn len(&self) -> usize {
        self.0.len()
    }
    /// `n` areas, none reached.
    fn reset(&mut self, n: usize) {
        self.0 = vec![0; n];
    }
    #[inline]
    fn get(&self, a: AreaId) -> Node {
        unpack(self.0[a])
    }
    #[inline]
    fn try_get(&self, a: AreaId) -> Option<Node> {
        self.0.get(a).map(|&v| unpack(v))
    }
    #[inline]
    fn set(&mut self, a: AreaId, node: Node) {
        self.0[a] = node.g.to_bits() as u128 | (node.parent as u128) << 64 | (node.stamp as u128) << 96;
    }
}

#[inline]
fn unpack(v: u128) -> Node {
    Node { g: f64::from_bits(v as u64), parent: (v >> 64) as u32, stamp: (v >> 96) as u32 }
}

/// A* (and Dijkstra) with reusable scratch space.
#[derive(Debug, Default, Clone)]
pub struct AStar {
    nodes: Nodes,
    generation: u32,
    heap: RadixHeap,
    steps: Vec<Step>,
    ahead: Vec<Step>,
}

impl AStar {
    /// A planner with empty scratch space.
    pub fn new() -> Self {
        Self::default()
    }

    fn reset(&mut self, n: usize) -> Result<(), PlanError> {
        if n >= NONE as usize {
            return Err(PlanError::TooLarge(n));
        }
        if self.nodes.len() != n || self.generation >= u32::MAX / 2 - 1 {
            self.nodes.reset(n);
            self.generation = 0;
        }
        self.generation += 1;
        self.heap.clear();
        Ok(())
    }

    #[inline]
    fn open_gen(&self) -> u32 {
        2 * self.generation
    }

    /// [`AStar::plan`] over a space known only as `dyn Space`: compiled for the grid itself when
    /// it is one, without a call through `dyn` per move.
    pub fn plan_in(&mut self, space: &dyn Space, req: &PlanRequest) -> Result<Option<Path>, PlanError> {
        match space.as_grid() {
            Some(grid) => self.plan(grid, req),
            None => self.plan(space, req),
        }
    }

    /// Plans a path; `Ok(None)` when the goal is blocked or unreachable.
    pub fn plan<S: Space + ?Sized>(
        &mut self,
        space: &S,
        req: &PlanRequest,
    ) -> Result<Option<Path>, PlanError> {
        let n = space.len();
        check(req, n)?;
        self.reset(n)?;
        if req.blocked.is_some_and(|b| b[req.goal]) {
            return Ok(None);
        }
        let (goal, open) = (req.goal, self.open_gen());
        let step_cost = |length: f64, edge: f32, to: AreaId| step_cost(req, length, edge, to);
        let heuristic = heuristic(space, req);
        self.nodes.set(req.start, Node { g: 0.0, parent: NONE, stamp: open });
        self.heap.push(heuristic(req.start), req.start as u32);
        let mut steps = std::mem::take(&mut self.steps);
        let mut ahead = std::mem::take(&mut self.ahead);
        let mut expanded = 0;
        let mut found = false;
        while let Some(area) = self.heap.pop() {
            let a = area as usize;
            let mut node = self.nodes.get(a);
            if node.stamp != open {
                continue; // closed already: a stale entry
            }
            node.stamp = open + 1;
            self.nodes.set(a, node);
            let g = node.g;
            expanded += 1;
            if a == goal {
                found = true;
                break;
            }
            space.neighbours(a, &mut steps);
            for s in &steps {
                let b = s.to;
                let nb = g + step_cost(s.length, s.cost, b);
                if !relax(&mut self.nodes, open, req.blocked, a, b, nb) {
                    continue;
                }
                if b == goal || !space.is_corridor(b) {
                    self.heap.push(nb + heuristic(b), b as u32);
                    continue;
                }
                // Along a corridor: follow it to its end instead of queueing every area of it.
                // Its areas are never queued; only where it ends (a junction, or the goal) is.
                let (mut prev, mut cur, mut gc) = (a, b, nb);
                loop {
                    space.neighbours(cur, &mut ahead);
                    let mut others = ahead.iter().filter(|t| t.to != prev);
                    let (Some(next), None) = (others.next(), others.next()) else {
                        // Entered other than by one of its two moves (from a start inside a
                        // wall): queue it as any other area.
                        self.heap.push(gc + heuristic(cur), cur as u32);
                        break;
                    };
                    let c = next.to;
                    let g2 = gc + step_cost(next.length, next.cost, c);
                    if !relax(&mut self.nodes, open, req.blocked, cur, c, g2) {
                        break; // blocked, or its far side is reached as cheaply already
                    }
                    expanded += 1;
                    (prev, cur, gc) = (cur, c, g2);
                    if cur == goal || !space.is_corridor(cur) {
                        self.heap.push(gc + heuristic(cur), cur as u32);
                        break;
                    }
                }
            }
        }
        self.ahead = ahead;
        self.steps = steps;
        if !found {
            return Ok(None);
        }
        let mut areas = vec![goal];
        let mut a = goal;
        while self.nodes.get(a).parent != NONE {
            a = self.nodes.get(a).parent as usize;
            areas.push(a);
        }
        areas.reverse();
        let length = path_length(space, &areas, &mut self.steps);
        Ok(Some(Path { areas, length, cost: self.nodes.get(goal).g, expanded }))
    }

    /// Dijkstra from `start` over unblocked areas: the metric path length to every area
    /// (`f64::INFINITY` where unreachable).
    pub fn distances<S: Space + ?Sized>(
        &mut self,
        space: &S,
        start: AreaId,
        blocked: Option<&[bool]>,
    ) -> Result<Vec<f64>, PlanError> {
        self.begin(space, start, blocked)?;
        let mut dist = vec![f64::INFINITY; space.len()];
        while let Some((a, g)) = self.settle(space, blocked, |_| 0.0) {
            dist[a] = g;
        }
        Ok(dist)
    }

    /// Starts a resumable search from `start` over metric step lengths: [`AStar::settle`] then
    /// settles one area at a time. Nothing of size `space.len()` is allocated or cleared, so a
    /// search that stops early costs only what it visited.
    pub fn begin<S: Space + ?Sized>(
        &mut self,
        space: &S,
        start: AreaId,
        blocked: Option<&[bool]>,
    ) -> Result<(), PlanError> {
        let n = space.len();
        check(&PlanRequest { blocked, ..PlanRequest::shortest(start, start) }, n)?;
        self.reset(n)?;
        self.nodes.set(start, Node { g: 0.0, parent: NONE, stamp: self.open_gen() });
        self.heap.push(0.0, start as u32);
        Ok(())
    }

    /// Starts a resumable search from every area of `sources` at once (path length 0), as
    /// [`AStar::begin`] does from one. [`AStar::root`] tells from which source a settled area
    /// was reached.
    pub fn begin_many<S: Space + ?Sized>(
        &mut self,
        space: &S,
        sources: &[AreaId],
        blocked: Option<&[bool]>,
        h: impl Fn(AreaId) -> f64,
    ) -> Result<(), PlanError> {
        let n = space.len();
        let first = sources.first().copied().unwrap_or(0);
        check(&PlanRequest { blocked, ..PlanRequest::shortest(first, first) }, n)?;
        self.reset(n)?;
        let open = self.open_gen();
        for &a in sources {
            if a >= n {
                return Err(PlanError::BadArea { what: "source", area: a, len: n });
            }
            self.nodes.set(a, Node { g: 0.0, parent: NONE, stamp: open });
            self.heap.push(h(a), a as u32);
        }
        Ok(())
    }

    /// The source (or start) at the end of `a`'s chain of parents in the current search.
    pub fn root(&self, mut a: AreaId) -> AreaId {
        while let Some(node) = self.nodes.try_get(a)
            && node.parent != NONE
        {
            a = node.parent as usize;
        }
        a
    }

    /// The areas from `a` back to its root, `a` first.
    pub fn chain(&self, mut a: AreaId) -> Vec<AreaId> {
        let mut out = vec![a];
        while let Some(node) = self.nodes.try_get(a)
            && node.parent != NONE
        {
            a = node.parent as usize;
            out.push(a);
        }
        out
    }

    /// Settles the next area of the search [`AStar::begin`] started: of the areas reached
    /// through unblocked ones, the one of least g + h, with its path length g. `h` must be a
    /// consistent lower bound on the distance to whatever the caller looks for (0 gives
    /// Dijkstra), the same over one search; then areas where h = 0 are settled in order of
    /// their true path length. `None` once everything reachable is settled.
    pub fn settle<S: Space + ?Sized>(
        &mut self,
        space: &S,
        blocked: Option<&[bool]>,
        h: impl Fn(AreaId) -> f64,
    ) -> Option<(AreaId, f64)> {
        let open = self.open_gen();
        let mut steps = std::mem::take(&mut self.steps);
        let mut found = None;
        while let Some(area) = self.heap.pop() {
            let a = area as usize;
            let mut node = self.nodes.get(a);
            if node.stamp != open {
                continue;
            }
            node.stamp = open + 1;
            self.nodes.set(a, node);
            let g = node.g;
            space.neighbours(a, &mut steps);
            for s in &steps {
                let nb = g + s.length;
                if relax(&mut self.nodes, open, blocked, a, s.to, nb) {
                    self.heap.push(nb + h(s.to), s.to as u32);
                }
            }
            found = Some((a, g));
            break;
        }
        self.steps = steps;
        found
    }

    /// Whether the current search has reached `a` (settled it, or offered it a path).
    pub fn reached(&self, a: AreaId) -> bool {
        self.nodes.try_get(a).is_some_and(|n| n.stamp == self.open_gen() || n.stamp == self.open_gen() + 1)
    }

    /// The path length to `a` when the current search has settled it.
    pub fn settled(&self, a: AreaId) -> Option<f64> {
        let node = self.nodes.try_get(a)?;
        (node.stamp == self.open_gen() + 1).then_some(node.g)
    }
}

/// Offers `to` the cost `g` through `from`: records it and returns true when `to` is neither
/// blocked nor closed and `g` beats what it has this query.
#[inline]
fn relax(nodes: &mut Nodes, open: u32, blocked: Option<&[bool]>, from: AreaId, to: AreaId, g: f64) -> bool {
    let nd = nodes.get(to);
    if blocked.is_some_and(|bl| bl[to]) || nd.stamp == open + 1 || (nd.stamp == open && g >= nd.g) {
        return false;
    }
    nodes.set(to, Node { g, parent: from as u32, stamp: open });
    true
}

/// The cost of a step of `length` (with the space's `edge` cost) that enters `to`:
/// length · (1 + edge + w·(1 − gain(to))).
#[inline]
pub(crate) fn step_cost(req: &PlanRequest, length: f64, edge: f32, to: AreaId) -> f64 {
    let mut c = length * (1.0 + edge as f64);
    if let Some(gain) = req.gain {
        c += length * req.gain_weight * (1.0 - gain[to] as f64);
    }
    c
}

/// The consistent heuristic towards `req.goal`: the space's own, plus what a gain bound
/// guarantees beyond its disc (see [`GainBound`]).
pub(crate) fn heuristic<'a, S: Space + ?Sized>(
    space: &'a S,
    req: &PlanRequest,
) -> impl Fn(AreaId) -> f64 + 'a {
    let goal = req.goal;
    let bound = req.gain_bound.filter(|_| req.gain.is_some()).and_then(|b| {
        let res = space.as_grid()?.resolution();
        let k = req.gain_weight * (1.0 - (b.max_gain as f64).clamp(0.0, 1.0));
        (k > 0.0).then_some((b.centre, b.radius + 2.0 * std::f64::consts::SQRT_2 * res, k))
    });
    move |a: AreaId| {
        let base = space.heuristic(a, goal);
        match bound {
            Some((c, r, k)) => {
                let p = space.centre(a);
                let d = ((p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y)).sqrt();
                base + k * (d - r).max(0.0)
            }
            None => base,
        }
    }
}

fn check(req: &PlanRequest, n: usize) -> Result<(), PlanError> {
    for (what, area) in [("start", req.start), ("goal", req.goal)] {
        if area >= n {
            return Err(PlanError::BadArea { what, area, len: n });
        }
    }
    if let Some(g) = req.gain
        && g.len() != n
    {
        return Err(PlanError::WrongLength { what: "gain", got: g.len(), len: n });
    }
    if let Some(b) = req.blocked
        && b.len() != n
    {
        return Err(PlanError::WrongLength { what: "blocked", got: b.len(), len: n });
    }
    if !(req.gain_weight.is_finite() && req.gain_weight >= 0.0) {
        return Err(PlanError::BadWeight(req.gain_weight));
    }
    Ok(())
}

/// Sum of the step lengths along consecutive areas.
pub(crate) fn path_length<S: Space + ?Sized>(space: &S, areas: &[AreaId], steps: &mut Vec<Step>) -> f64 {
    areas
        .windows(2)
        .map(|w| {
            space.neighbours(w[0], steps);
            steps.iter().find(|s| s.to == w[1]).map_or(f64::NAN, |s| s.length)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point2;
    use crate::space::GridSpace;
    use proptest::prelude::*;

    fn grid(rows: &[&str]) -> GridSpace {
        GridSpace::from_ascii(rows, 1.0, Point2::default(), ".", "").unwrap()
    }

    #[test]
    fn shortest_path_around_a_wall() {
        let g = grid(&[".....", ".###.", "....."]);
        let mut p = AStar::new();
        let (s, t) = (g.id(0, 1), g.id(4, 1));
        let path = p.plan(&g, &PlanRequest::shortest(s, t)).unwrap().unwrap();
        // No corner cutting: the diagonals at the wall's ends are closed, so 1 + 4 + 1.
        assert!((path.length - 6.0).abs() < 1e-9, "{}", path.length);
        assert_eq!(path.areas.first(), Some(&s));
        assert_eq!(path.areas.last(), Some(&t));
    }

    #[test]
    fn low_gain_areas_are_avoided_and_blocked_never_entered() {
        let g = grid(&[".....", ".....", "....."]);
        let (s, t) = (g.id(0, 1), g.id(4, 1));
        let mut gain = vec![1.0f32; g.len()];
        for i in 1..4 {
            gain[g.id(i, 1)] = 0.0;
        }
        let mut p = AStar::new();
        let req = PlanRequest {
            start: s,
            goal: t,
            gain: Some(&gain),
            blocked: None,
            gain_weight: 5.0,
            gain_bound: None,
        };
        let path = p.plan(&g, &req).unwrap().unwrap();
        assert!(path.areas.iter().all(|&a| a == s || a == t || g.cell(a).1 != 1));
        let mut blocked = vec![false; g.len()];
        for j in 0..3 {
            blocked[g.id(2, j)] = true;
        }
        let req = PlanRequest { blocked: Some(&blocked), ..PlanRequest::shortest(s, t) };
        assert_eq!(p.plan(&g, &req).unwrap(), None);
        assert!(matches!(p.plan(&g, &PlanRequest::shortest(s, 99)), Err(PlanError::BadArea { .. })));
        let req = PlanRequest { gain_weight: -1.0, ..PlanRequest::shortest(s, t) };
        assert!(matches!(p.plan(&g, &req), Err(PlanError::BadWeight(_))));
    }

    #[test]
    fn radix_heap_pops_in_key_order() {
        let mut h = RadixHeap::default();
        let keys = [5.0, 1.5, 1.5, 3.25, 0.0, 1e9, 2.0];
        for (i, &k) in keys.iter().enumerate() {
            h.push(k, i as u32);
        }
        let key = |a: u32| if a == 99 { 2.5 } else { keys[a as usize] };
        let mut out = Vec::new();
        while let Some(a) = h.pop() {
            out.push(key(a));
            if key(a) == 2.0 {
                h.push(2.5, 99); // monotone pushes while popping
            }
        }
        assert_eq!(out, vec![0.0, 1.5, 1.5, 2.0, 2.5, 3.25, 5.0, 1e9]);
        assert!(h.pop().is_none());
    }

    #[test]
    fn dijkstra_agrees_with_astar() {
        let g = grid(&["..#.....", "..#.##..", "....#...", ".##.#.#.", "........"]);
        let mut p = AStar::new();
        let d = p.distances(&g, g.id(0, 0), None).unwrap();
        for (t, &dt) in d.iter().enumerate() {
            let a = p.plan(&g, &PlanRequest::shortest(g.id(0, 0), t)).unwrap();
            match a {
                Some(path) => assert!((path.length - dt).abs() < 1e-9),
                None => assert!(dt.is_infinite()),
            }
        }
    }

    /// A `side` × `side` grid of 0.5 m cells from random bytes: a cell under 2 is a wall.
    fn walled(cells: &[u8], side: usize) -> GridSpace {
        use crate::space::Occupancy;
        let occ = cells.iter().map(|&c| if c < 2 { Occupancy::Occupied } else { Occupancy::Free }).collect();
        GridSpace::new(side, side, 0.5, Point2::default(), occ, Default::default()).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn paths_respect_blocks_and_lower_bounds(
            cells in proptest::collection::vec(0u8..10, 144),
            gains in proptest::collection::vec(0.0f32..=1.0, 144),
            s in 0usize..144, t in 0usize..144, w in 0.0f64..10.0,
        ) {
            let g = walled(&cells, 12);
            let blocked: Vec<bool> = cells.iter().map(|&c| c == 2).collect();
            let req = PlanRequest { start: s, goal: t, gain: Some(&gains), blocked: Some(&blocked), gain_weight: w, gain_bound: None };
            if let Some(path) = AStar::new().plan(&g, &req).unwrap() {
                for &a in &path.areas[1..] {
                    prop_assert!(g.passable(a) && !blocked[a]);
                }
                prop_assert!(path.length + 1e-9 >= g.centre(s).dist(g.centre(t)));
                prop_assert!(path.cost + 1e-9 >= path.length);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// A gain bound outside a disc changes how much A* expands, never the cost it finds.
        #[test]
        fn a_gain_bound_keeps_the_optimal_cost(
            cells in proptest::collection::vec(0u8..10, 400),
            inside in proptest::collection::vec(0.0f32..=1.0, 400),
            s in 0usize..400, t in 0usize..400, w in 0.0f64..6.0,
            cx in 0.0f64..10.0, cy in 0.0f64..10.0, r in 0.0f64..4.0, lambda in 0.0f32..=1.0,
        ) {
            let g = walled(&cells, 20);
            let c = Point2::new(cx, cy);
            // Any gain inside the disc, at most λ outside it, as a region of interest gives.
            let gains: Vec<f32> = (0..400).map(|a| if g.centre(a).dist(c) <= r { inside[a] } else { inside[a] * lambda }).collect();
            let plain = PlanRequest { start: s, goal: t, gain: Some(&gains), blocked: None, gain_weight: w, gain_bound: None };
            let bound = GainBound { centre: c, radius: r, max_gain: lambda };
            let tight = PlanRequest { gain_bound: Some(bound), ..plain };
            let a = AStar::new().plan(&g, &plain).unwrap();
            let b = AStar::new().plan(&g, &tight).unwrap();
            prop_assert_eq!(a.is_some(), b.is_some());
            if let (Some(a), Some(b)) = (a, b) {
                prop_assert!((a.cost - b.cost).abs() <= 1e-9 * a.cost.max(1.0), "{} vs {}", a.cost, b.cost);
            }
        }
    }

    /// The same grid without corridors: the planner then queues every area.
    struct Plain<'a>(&'a GridSpace);

    impl Space for Plain<'_> {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn centre(&self, a: AreaId) -> Point2 {
            self.0.centre(a)
        }
        fn extent(&self, a: AreaId) -> f64 {
            self.0.extent(a)
        }
        fn label(&self, a: AreaId) -> Option<&str> {
            self.0.label(a)
        }
        fn static_cost(&self, a: AreaId) -> f32 {
            self.0.static_cost(a)
        }
        fn neighbours(&self, a: AreaId, out: &mut Vec<Step>) {
            self.0.neighbours(a, out)
        }
        fn locate(&self, p: Point2) -> Option<AreaId> {
            self.0.locate(p)
        }
        fn line_of_sight(&self, a: Point2, b: Point2) -> bool {
            self.0.line_of_sight(a, b)
        }
        fn kind(&self) -> &'static str {
            "plain grid"
        }
        fn heuristic(&self, a: AreaId, b: AreaId) -> f64 {
            self.0.heuristic(a, b)
        }
    }

    #[test]
    fn corridors_are_found_and_walked() {
        // A one-cell corridor from the room on the left to the one on the right.
        let g = grid(&["###########", "#..#####..#", "#.........#", "#..#####..#", "###########"]);
        assert!(g.is_corridor(g.id(5, 2)) && !g.is_corridor(g.id(1, 2)) && !g.is_corridor(g.id(2, 2)));
        let req = PlanRequest::shortest(g.id(1, 1), g.id(9, 3));
        let walked = AStar::new().plan(&g, &req).unwrap().unwrap();
        let queued = AStar::new().plan(&Plain(&g), &req).unwrap().unwrap();
        assert!((walked.length - queued.length).abs() < 1e-12);
        let mut steps = Vec::new();
        for w in walked.areas.windows(2) {
            g.neighbours(w[0], &mut steps);
            assert!(steps.iter().any(|s| s.to == w[1]), "{} → {} is not a move", w[0], w[1]);
        }
        // A goal inside the corridor, and a corridor blocked half way.
        let inside = PlanRequest::shortest(g.id(1, 1), g.id(5, 2));
        assert_eq!(AStar::new().plan(&g, &inside).unwrap().unwrap().areas.last(), Some(&g.id(5, 2)));
        let mut blocked = vec![false; g.len()];
        blocked[g.id(6, 2)] = true;
        let req = PlanRequest { blocked: Some(&blocked), ..req };
        assert!(AStar::new().plan(&g, &req).unwrap().is_none());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        /// Walking corridors changes no cost: on maze-like grids (a third of the cells walls),
        /// with gains, blocks and any start and goal, the planner finds the cost it finds when
        /// it queues every area, and a path of moves.
        #[test]
        fn corridor_walks_keep_costs_optimal(
            walls in proptest::collection::vec(proptest::bool::weighted(0.35), 196),
            gains in proptest::collection::vec(0.0f32..=1.0, 196),
            blocked in proptest::collection::vec(proptest::bool::weighted(0.05), 196),
            s in 0usize..196, t in 0usize..196, w in 0.0f64..4.0,
        ) {
            let occ = walls.iter().map(|&c| if c { crate::space::Occupancy::Occupied } else { crate::space::Occupancy::Free }).collect();
            let g = GridSpace::new(14, 14, 1.0, Point2::default(), occ, Default::default()).unwrap();
            let req = PlanRequest { start: s, goal: t, gain: Some(&gains), blocked: Some(&blocked), gain_weight: w, gain_bound: None };
            let walked = AStar::new().plan(&g, &req).unwrap();
            let queued = AStar::new().plan(&Plain(&g), &req).unwrap();
            prop_assert_eq!(walked.is_some(), queued.is_some());
            if let (Some(a), Some(b)) = (walked, queued) {
                prop_assert!((a.cost - b.cost).abs() <= 1e-9 * b.cost.max(1.0), "{} vs {}", a.cost, b.cost);
                let mut steps = Vec::new();
                for p in a.areas.windows(2) {
                    g.neighbours(p[0], &mut steps);
                    prop_assert!(steps.iter().any(|s| s.to == p[1]));
                }
                prop_assert_eq!(a.areas.first(), Some(&s));
                prop_assert_eq!(a.areas.last(), Some(&t));
            }
        }
    }
}
