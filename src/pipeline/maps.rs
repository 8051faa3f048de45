//! The maps of a STAM kept from one tick to the next: A_E^i, A_E, the gain map m and the
//! cropped areas, brought to a new s_E(t) by recomputing only what can have changed.
//!
//! **What can matter.** When φ is 0 wherever one input is 0 ([`Phi::absorbs_zero`]: a product,
//! a minimum, a weighted geometric mean) and that input has a bounded support outside which it
//! is 0 (a distance band), A_E is 0 outside that disc whatever the other layers say. The
//! smallest such disc is the *region of interest*: scoring layers are evaluated only there
//! (elsewhere their maps hold NaN, "not evaluated"), A_E is 0 outside it, the gain there is
//! λ(1 − cost), and selection looks for candidates only inside it. Constraint layers
//! (`crop_below`) are evaluated over their whole support, since the planner must avoid what they
//! crop anywhere.
//!
//! **What changed.** A layer is evaluated again only when its evaluator's
//! [`inputs`](crate::affordance::Evaluator::inputs) differ from the last tick's (or are
//! unknown), or, for a scoring layer, when the region of interest moved; with a bounded support
//! on both ticks only the old and the new disc are written. A_E, m and the crop are then
//! recomputed over the areas written. [`Maps::update`] with `full = true` recomputes everything
//! instead; the two give the same maps (a property test over random tracks holds them to it).
//!
//! **A first tick** is no exception: fresh maps hold A_E = 0, m = λ(1 − cost) and the lethal
//! crop, which is what every area outside the region of interest and the constraints' supports
//! gets, so only the areas those hold are composed. The scoring layers keep their values over
//! the region of interest only, and a constraint beside one over its support only
//! ([`Maps::layer`] spreads them over the whole map on demand): a first tick over 1.7 M cells
//! writes no map of that size but the gain and the crop. A property test holds a first tick to
//! the definition evaluated at every area.

use super::Config;
use super::positions::Positions;
use crate::affordance::{Context, Evaluator, Support, fill_areas, values_at};
use crate::error::Error;
use crate::gain::gain_at;
use crate::map::AreaMap;
use crate::space::{AreaId, Space, is_lethal};
use crate::state::{Task, WorldState};
use std::borrow::Cow;

/// A disc of the space and the areas whose centres it holds.
#[derive(Debug, Clone, Default)]
struct Window {
    disc: Option<(crate::geom::Point2, f64)>,
    areas: Vec<AreaId>,
}

impl Window {
    fn of(space: &dyn Space, centre: crate::geom::Point2, radius: f64) -> Self {
        let mut areas = Vec::new();
        space.areas_within(centre, radius, &mut areas);
        Self { disc: Some((centre, radius)), areas }
    }
}

/// One layer's values.
#[derive(Debug, Clone)]
enum Values {
    /// Every area's.
    Dense(AreaMap),
    /// Only the region of interest's, in the order of its areas (NaN elsewhere): a first tick
    /// writes a few thousand values, not a map of millions.
    Region(Vec<f32>),
    /// A constraint's beside a region of interest: those of the areas of its support, the
    /// constant `outside` elsewhere; `pos` finds an area in `areas`.
    Support { outside: f32, areas: Vec<AreaId>, values: Vec<f32>, pos: Positions },
}

impl Values {
    /// The value at `a`, given the region's positions.
    #[inline]
    fn at(&self, a: AreaId, roi_pos: &Positions) -> f32 {
        match self {
            Values::Dense(m) => m[a],
            Values::Region(v) => roi_pos.get(a).map_or(f32::NAN, |k| v[k]),
            Values::Support { outside, values, pos, .. } => pos.get(a).map_or(*outside, |k| values[k]),
        }
    }
}

impl Default for Values {
    fn default() -> Self {
        Values::Dense(AreaMap::default())
    }
}

/// One layer's map and what it was computed from.
#[derive(Debug, Clone, Default)]
struct LayerState {
    values: Values,
    /// The support of the last evaluation.
    support: Option<Support>,
    /// The inputs of the last evaluation (bit patterns; `None`: unknown).
    inputs: Option<Vec<u64>>,
    /// Evaluated only inside the region of interest (a scoring layer).
    restricted: bool,
    /// The region of interest it was evaluated over, when restricted.
    over: Option<(crate::geom::Point2, f64)>,
    valid: bool,
}

/// What the last [`Maps::update`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UpdateStats {
    /// Area evaluations by the layers (one area of one layer counts one).
    pub evaluated: usize,
    /// Areas whose A_E, gain and crop were recomputed.
    pub recomposed: usize,
    /// Layers evaluated again.
    pub layers_changed: usize,
    /// Areas in the region of interest (all areas when there is none).
    pub region: usize,
}

/// The maps of a STAM over one space and one cost map, kept between ticks. Call
/// [`Maps::update`] with the same space and cost map every time (a different one needs a new
/// `Maps`, or [`Maps::reset`]).
#[derive(Debug, Clone, Default)]
pub struct Maps {
    n: usize,
    layers: Vec<LayerState>,
    composed: AreaMap,
    gain: AreaMap,
    blocked: Vec<bool>,
    roi: Window,
    /// Where each area of the region of interest sits in its list.
    roi_pos: Positions,
    has_roi: bool,
    dirty: Vec<AreaId>,
    /// The last update may have changed any area (`changed` is then `None`).
    all: bool,
    /// A bit per area, set while an update lists the areas to recompose (each once); all
    /// clear between updates.
    seen: Vec<u64>,
    stats: UpdateStats,
    /// The values [`Maps::keep_out`] replaced: (area, A_E, m, blocked).
    kept_out: Vec<(AreaId, f32, f32, bool)>,
}

/// A map of `n` areas holding `values` at `areas` and `rest` elsewhere.
fn spread(n: usize, rest: f32, areas: &[AreaId], values: &[f32]) -> AreaMap {
    let mut m = AreaMap::filled(n, rest);
    for (&a, &x) in areas.iter().zip(values) {
        m[a] = x;
    }
    m
}

fn bits(v: Option<Vec<f64>>) -> Option<Vec<u64>> {
    v.map(|v| v.into_iter().map(f64::to_bits).collect())
}

impl Maps {
    /// Empty maps, filled by the first [`Maps::update`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets everything: the next update recomputes all.
    pub fn reset(&mut self) {
        self.restore();
        self.n = 0;
    }

    /// A_E.
    pub fn composed(&self) -> &AreaMap {
        &self.composed
    }
    /// The gain map m.
    pub fn gain(&self) -> &AreaMap {
        &self.gain
    }
    /// Areas the robot may not enter: lethal cost, or cropped by a constraint layer.
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }
    /// A_E^i of layer `i` (NaN where it was not evaluated: outside the region of interest).
    /// A layer kept only over the region of interest is spread over a whole map here.
    pub fn layer(&self, i: usize) -> Option<Cow<'_, AreaMap>> {
        Some(match &self.layers.get(i)?.values {
            Values::Dense(m) => Cow::Borrowed(m),
            Values::Region(v) => Cow::Owned(spread(self.n, f32::NAN, &self.roi.areas, v)),
            Values::Support { outside, areas, values, .. } => {
                Cow::Owned(spread(self.n, *outside, areas, values))
            }
        })
    }
    /// Hands over A_E, m and the blocked areas, leaving the maps to start afresh at the next
    /// update (the layers stay until then).
    pub(crate) fn take_outputs(&mut self) -> (AreaMap, AreaMap, Vec<bool>) {
        self.restore();
        (
            std::mem::take(&mut self.composed),
            std::mem::take(&mut self.gain),
            std::mem::take(&mut self.blocked),
        )
    }

    /// A_E^i of layer `i` over every area when the maps hold it so (evaluated everywhere, or
    /// over a support with the constant outside it), `None` for a layer kept over the region
    /// of interest only.
    pub(crate) fn complete_layer(&self, i: usize) -> Option<Cow<'_, AreaMap>> {
        match &self.layers.get(i)?.values {
            Values::Region(_) => None,
            _ => self.layer(i),
        }
    }

    /// The areas whose A_E, gain or crop the last update may have changed, each once; `None`
    /// when any may have: it recomputed every area, or started from fresh maps (which hold
    /// nothing of the last ones).
    pub fn changed(&self) -> Option<&[AreaId]> {
        (!self.all).then_some(&self.dirty[..])
    }
    /// What the last update did.
    pub fn stats(&self) -> UpdateStats {
        self.stats
    }
    /// The areas that can reach a positive A_E (the region of interest), or `None` when every
    /// area can.
    pub fn region(&self) -> Option<&[AreaId]> {
        self.has_roi.then_some(&self.roi.areas[..])
    }

    /// Runs `f` on these maps with A_E and m replaced at `areas` by `likelihood` and `gain`
    /// (one value each per area), then puts the values back: a selection over anticipated
    /// values ([`crate::live::Horizon`]) without copying whole maps.
    pub(crate) fn with_overrides<R>(
        &mut self,
        areas: &[AreaId],
        likelihood: &[f32],
        gain: &[f32],
        f: impl FnOnce(&Maps) -> R,
    ) -> R {
        let saved: Vec<(f32, f32)> = areas.iter().map(|&a| (self.composed[a], self.gain[a])).collect();
        for ((&a, &l), &g) in areas.iter().zip(likelihood).zip(gain) {
            self.composed[a] = l;
            self.gain[a] = g;
        }
        let r = f(self);
        for (&a, (l, g)) in areas.iter().zip(saved) {
            self.composed[a] = l;
            self.gain[a] = g;
        }
        r
    }

    /// Keeps a robot out of areas others hold ([`crate::team`]) until [`Maps::restore`] (or
    /// the next [`Maps::update`]) puts the values back: `blocked` areas are blocked (no goal
    /// there, no path through them); `no_goal` areas get A_E = 0 and m = 0 (no goal there at
    /// a threshold above 0) and stay passable.
    pub(crate) fn keep_out(&mut self, no_goal: &[AreaId], blocked: &[AreaId]) {
        self.restore();
        for &a in no_goal.iter().chain(blocked).filter(|&&a| a < self.n) {
            self.kept_out.push((a, self.composed[a], self.gain[a], self.blocked[a]));
        }
        for &a in no_goal.iter().filter(|&&a| a < self.n) {
            self.composed[a] = 0.0;
            self.gain[a] = 0.0;
        }
        for &a in blocked.iter().filter(|&&a| a < self.n) {
            self.blocked[a] = true;
        }
    }

    /// Puts back what [`Maps::keep_out`] replaced.
    pub(crate) fn restore(&mut self) {
        // Last saved first: an area saved twice gets its first (true) values back.
        while let Some((a, l, g, b)) = self.kept_out.pop() {
            if a < self.n {
                self.composed[a] = l;
                self.gain[a] = g;
                self.blocked[a] = b;
            }
        }
    }

    /// What the region of interest says of the gain: outside it A_E = 0, so m = λ(1 − cost)
    /// ≤ λ, a bound the planner turns into a tighter heuristic.
    pub fn gain_bound(&self, config: &Config) -> Option<crate::plan::GainBound> {
        let (centre, radius) = self.roi.disc.filter(|_| self.has_roi)?;
        Some(crate::plan::GainBound { centre, radius, max_gain: config.lambda as f32 })
    }

    fn initialise(&mut self, config: &Config, space: &dyn Space, cost: &[f32]) {
        let n = space.len();
        let lambda = config.lambda as f32;
        self.n = n;
        self.layers = config.layers.iter().map(|_| LayerState::default()).collect();
        self.composed = AreaMap::filled(n, 0.0);
        self.gain = AreaMap::from_vec(cost.iter().map(|&c| gain_at(c, 0.0, lambda)).collect());
        self.blocked = cost.iter().map(|&c| is_lethal(c)).collect();
        self.roi = Window::default();
        self.roi_pos = Positions::default();
        self.has_roi = false;
    }

    /// Brings the maps to `state` for `task` (the task of every layer not bound to one of its
    /// own). `full` recomputes every map over every area, as a first tick does.
    pub fn update(
        &mut self,
        config: &Config,
        space: &dyn Space,
        cost: &[f32],
        state: &WorldState,
        task: &Task,
        full: bool,
    ) -> Result<UpdateStats, Error> {
        self.restore();
        let n = space.len();
        if cost.len() != n {
            return Err(Error::Parameter(format!("cost map has {} values for {n} areas", cost.len())));
        }
        let first = self.n != n || self.layers.len() != config.layers.len() || self.composed.len() != n;
        // Fresh maps hold what no layer has touched (A_E = 0, m = λ(1 − cost), blocked where
        // lethal): only what the layers write needs composing, not every area.
        let fresh = first || full;
        if fresh {
            self.initialise(config, space, cost);
        }
        let mut evaluators: Vec<Box<dyn Evaluator + '_>> = config
            .layers
            .iter()
            .map(|l| l.affordance.prepare(&Context { space, state, task: l.task_or(task) }))
            .collect::<Result<_, _>>()?;
        let mut stats = UpdateStats::default();
        // The region of interest: the smallest zero-outside support of an absorbing input.
        let roi_disc = evaluators
            .iter()
            .enumerate()
            .filter(|(i, _)| config.phi.absorbs_zero(*i))
            .filter_map(|(_, e)| e.support())
            .filter(|s| s.outside == 0.0)
            .map(|s| (s.centre, s.radius))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let previous = std::mem::take(&mut self.roi);
        let had_roi = self.has_roi;
        let same_disc = roi_disc.is_some() && had_roi && previous.disc == roi_disc;
        // The old region, kept only when the region moved (the areas that leave it).
        let old_roi = if same_disc {
            self.roi = previous;
            Window::default()
        } else {
            self.roi = match roi_disc {
                Some((c, r)) => Window::of(space, c, r),
                None => Window::default(),
            };
            previous
        };
        self.has_roi = roi_disc.is_some();
        let roi_moved = !same_disc && (had_roi || self.has_roi);
        if roi_moved {
            self.roi_pos.index(space, &self.roi.areas);
        }
        stats.region = if self.has_roi { self.roi.areas.len() } else { n };
        let mut dirty = std::mem::take(&mut self.dirty);
        dirty.clear();
        let mut everything = false;
        // A restricted layer was written: A_E changes over the whole region.
        let mut region_written = false;
        for ((layer, ev), st) in config.layers.iter().zip(&mut evaluators).zip(&mut self.layers) {
            let inputs = bits(ev.inputs());
            let support = ev.support();
            let restricted = self.has_roi && layer.crop_below.is_none();
            let same_inputs = st.valid && inputs.is_some() && inputs == st.inputs && support == st.support;
            let same_extent = st.restricted == restricted && (!restricted || st.over == self.roi.disc);
            if same_inputs && same_extent {
                continue;
            }
            stats.layers_changed += 1;
            if restricted {
                // Inside the region of interest only; NaN elsewhere.
                if !st.valid || !st.restricted {
                    // Outside the region A_E = 0 whatever this layer held there before; fresh
                    // maps hold that already.
                    everything |= !fresh;
                }
                if let Some((c, r)) = self.roi.disc {
                    ev.restrict(c, r);
                }
                let mut region = match std::mem::take(&mut st.values) {
                    Values::Region(v) => v,
                    _ => Vec::new(),
                };
                values_at(&**ev, space, &self.roi.areas, &mut region);
                st.values = Values::Region(region);
                stats.evaluated += self.roi.areas.len();
                region_written = true;
                st.over = self.roi.disc;
            } else if let (true, Some(s)) = (self.has_roi, support) {
                // A constraint beside a region of interest, kept over its support only: a first
                // tick writes its disc, not a map of millions.
                let mut areas = Vec::new();
                space.areas_within(s.centre, s.radius, &mut areas);
                let mut values = Vec::new();
                values_at(&**ev, space, &areas, &mut values);
                stats.evaluated += areas.len();
                let mut pos = match std::mem::take(&mut st.values) {
                    Values::Support { outside, areas: old, pos, .. } => {
                        if !(st.valid && outside == s.outside) {
                            everything = true;
                        }
                        // The areas that leave the support.
                        dirty.extend_from_slice(&old);
                        pos
                    }
                    // Fresh maps hold what it is outside, unless that crops.
                    _ => {
                        everything |= !(fresh && layer.crop_below.is_none_or(|c| s.outside >= c));
                        Positions::default()
                    }
                };
                pos.index(space, &areas);
                dirty.extend_from_slice(&areas);
                st.values = Values::Support { outside: s.outside, areas, values, pos };
                st.over = None;
            } else {
                let (mut map, kept) = match std::mem::take(&mut st.values) {
                    Values::Dense(m) if m.len() == n => (m, true),
                    _ => (AreaMap::filled(n, 0.0), false),
                };
                match (kept && st.valid && !st.restricted, st.support, support) {
                    (true, Some(old), Some(new)) if old.outside == new.outside => {
                        let mut areas = Vec::new();
                        space.areas_within(old.centre, old.radius, &mut areas);
                        for &a in &areas {
                            map[a] = new.outside;
                        }
                        dirty.extend_from_slice(&areas);
                        space.areas_within(new.centre, new.radius, &mut areas);
                        fill_areas(&**ev, space, &areas, &mut map);
                        stats.evaluated += areas.len();
                        dirty.extend_from_slice(&areas);
                    }
                    _ => {
                        crate::affordance::fill(&**ev, space, &mut map);
                        stats.evaluated += n;
                        everything = true;
                    }
                }
                st.values = Values::Dense(map);
                st.over = None;
            }
            st.inputs = inputs;
            st.support = support;
            st.restricted = restricted;
            st.valid = true;
        }
        if roi_moved || region_written {
            dirty.extend_from_slice(&self.roi.areas);
            dirty.extend(old_roi.areas.iter().filter(|&&a| self.roi_pos.get(a).is_none()));
            // A region that appears or goes changes A_E everywhere, except on fresh maps, where
            // A_E = 0 outside it already.
            if had_roi != self.has_roi && !(fresh && self.has_roi) {
                everything = true;
            }
        }
        // A_E, m and the crop where anything was written.
        if everything {
            dirty.clear();
        } else {
            // Each area once (the old and the new discs overlap).
            let words = n.div_ceil(64);
            if self.seen.len() != words {
                self.seen = vec![0; words];
            }
            let seen = &mut self.seen;
            dirty.retain(|&a| {
                let (w, bit) = (a / 64, 1u64 << (a % 64));
                let first = seen[w] & bit == 0;
                seen[w] |= bit;
                first
            });
            // All clear again for the next update.
            for &a in &dirty {
                seen[a / 64] = 0;
            }
        }
        let lambda = config.lambda as f32;
        let (layers, roi_pos, has_roi) = (&self.layers, &self.roi_pos, self.has_roi);
        // A_E^i at `a`.
        let value = |l: &LayerState, a: AreaId| l.values.at(a, roi_pos);
        // (A_E, m, blocked) of one area, from the layers' maps.
        let recompose = |buf: &mut Vec<f32>, a: AreaId| {
            let composed = if has_roi && roi_pos.get(a).is_none() {
                0.0
            } else {
                buf.clear();
                buf.extend(layers.iter().map(|l| value(l, a)));
                config.phi.combine(buf, config.unknown)
            };
            let mut blocked = is_lethal(cost[a]);
            for (layer, l) in config.layers.iter().zip(layers) {
                if let Some(c) = layer.crop_below {
                    blocked |= value(l, a) < c;
                }
            }
            (composed, gain_at(cost[a], composed, lambda), blocked)
        };
        use rayon::prelude::*;
        const CHUNK: usize = 4096;
        const PARALLEL: usize = 1 << 16;
        if everything {
            // Every area, in place.
            self.composed
                .par_chunks_mut(CHUNK)
                .zip(self.gain.par_chunks_mut(CHUNK))
                .zip(self.blocked.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(k, ((c, g), b))| {
                    let mut buf = Vec::with_capacity(layers.len());
                    for i in 0..c.len() {
                        (c[i], g[i], b[i]) = recompose(&mut buf, k * CHUNK + i);
                    }
                });
        } else if dirty.len() < PARALLEL {
            // A tick's windows: not worth waking other threads for (and on a loaded machine
            // waiting for them costs more than the work).
            let mut buf = Vec::with_capacity(layers.len());
            for &a in &dirty {
                let (composed, gain, blocked) = recompose(&mut buf, a);
                self.composed[a] = composed;
                self.gain[a] = gain;
                self.blocked[a] = blocked;
            }
        } else {
            let results: Vec<(f32, f32, bool)> = dirty
                .par_chunks(CHUNK)
                .flat_map_iter(|chunk| {
                    let mut buf = Vec::with_capacity(layers.len());
                    chunk.iter().map(move |&a| recompose(&mut buf, a)).collect::<Vec<_>>()
                })
                .collect();
            for (&a, (composed, gain, blocked)) in dirty.iter().zip(results) {
                self.composed[a] = composed;
                self.gain[a] = gain;
                self.blocked[a] = blocked;
            }
        }
        stats.recomposed = if everything { n } else { dirty.len() };
        self.dirty = dirty;
        self.all = everything || fresh;
        self.stats = stats;
        Ok(stats)
    }
}
