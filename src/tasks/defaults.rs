//! The defaults of each task kind, and the presets made of them: the following STAM of the
//! paper's experiment ([`following_config`]) and its a-module ([`following_library`]).

use super::TaskLayer;
use crate::affordance::{BearingSector, DistanceBand, KeepAway, PersonalSpace, Visibility};
use crate::compose::Phi;
use crate::library::{Library, Signature};
use crate::pipeline::Config;
use crate::state::TaskKind;

/// The default layers of a task kind (see the module docs for where they come from).
pub fn default_layers(kind: TaskKind) -> Vec<TaskLayer> {
    use std::f64::consts::PI;
    let personal = || {
        TaskLayer::new(
            "personal-space",
            Signature::PersonalSpace(PersonalSpace { exclude_target: true, ..Default::default() }),
        )
        .crop_below(0.3)
    };
    let visible =
        || TaskLayer::new("target-visible", Signature::Visibility(Visibility { max_range: 8.0, soft: 1.0 }));
    match kind {
        // The order of `following_library`, so that `following_config` is these.
        TaskKind::Follow => vec![
            TaskLayer::new(
                "follow-behind",
                Signature::BearingSector(BearingSector {
                    centre: PI,
                    half_width: 0.6,
                    soft: 1.2,
                    use_motion: true,
                }),
            )
            .weight(0.5),
            TaskLayer::new(
                "follow-distance",
                Signature::DistanceBand(DistanceBand { min: 1.2, max: 2.0, soft: 0.6 }),
            ),
            personal(),
            visible(),
        ],
        TaskKind::Approach => vec![
            TaskLayer::new(
                "approach-distance",
                Signature::DistanceBand(DistanceBand { min: 0.8, max: 1.2, soft: 0.5 }),
            ),
            TaskLayer::new(
                "approach-front",
                Signature::BearingSector(BearingSector {
                    centre: 0.0,
                    half_width: 0.6,
                    soft: 0.9,
                    use_motion: false,
                }),
            )
            .weight(0.5),
            personal(),
            visible(),
        ],
        // Where no fixed sensor watches, weighted by how long ago the robot looked.
        TaskKind::Patrol => vec![
            TaskLayer::new("unwatched", Signature::Coverage(crate::affordance::Coverage::default())),
            TaskLayer::new("stale", Signature::Staleness(crate::affordance::Staleness::default())),
        ],
        TaskKind::Avoid => {
            vec![TaskLayer::new("keep-away", Signature::KeepAway(KeepAway::default())).crop_below(0.01)]
        }
    }
}

/// The following STAM: distance band × behind × personal space (cropping below 0.3) ×
/// visibility, combined by a weighted geometric mean (the bearing at half weight): the
/// defaults of a Follow task ([`default_layers`]), unbound.
pub fn following_config() -> Config {
    let (mut layers, mut weights) = (Vec::new(), Vec::new());
    for l in default_layers(TaskKind::Follow) {
        layers.push(l.layer());
        weights.push(l.weight);
    }
    let mut c = Config::new(layers);
    c.phi = Phi::WeightedGeometricMean(weights);
    c
}

/// Designed signatures for following a person, from human-robot following studies
/// (preferred distances about 1.2–2.0 m, behind the person): `follow-distance`,
/// `follow-behind`, `personal-space` (others' proxemic zones, the target's own excluded) and
/// `target-visible` (8 m range).
pub fn following_library() -> Library {
    let mut l = Library::default();
    for layer in default_layers(TaskKind::Follow) {
        l.insert(layer.name, layer.signature);
    }
    l
}
