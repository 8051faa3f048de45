//! The a-module: a library of signatures θ.
//!
//! A [`Signature`] is serialisable data that *is* an STA function (it implements
//! [`Affordance`]); a [`Library`] names them so that worlds and tasks refer to them by name.

use crate::affordance::{
    Affordance, AffordanceError, BearingSector, Context, DistanceBand, Evaluator, PersonalSpace,
    SemanticLabels, Visibility,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A designed signature θ, one variant per built-in STA function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Signature {
    /// See [`DistanceBand`].
    DistanceBand(DistanceBand),
    /// See [`BearingSector`].
    BearingSector(BearingSector),
    /// See [`PersonalSpace`].
    PersonalSpace(PersonalSpace),
    /// See [`Visibility`].
    Visibility(Visibility),
    /// See [`SemanticLabels`].
    Semantic(SemanticLabels),
}

impl Signature {
    fn inner(&self) -> &dyn Affordance {
        match self {
            Signature::DistanceBand(s) => s,
            Signature::BearingSector(s) => s,
            Signature::PersonalSpace(s) => s,
            Signature::Visibility(s) => s,
            Signature::Semantic(s) => s,
        }
    }
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        match self {
            Signature::DistanceBand(s) => s.validate(),
            Signature::BearingSector(s) => s.validate(),
            Signature::PersonalSpace(s) => s.validate(),
            Signature::Visibility(s) => s.validate(),
            Signature::Semantic(s) => s.validate(),
        }
    }
}

impl Affordance for Signature {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.inner().prepare(ctx)
    }
}

/// Named signatures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Library {
    /// Signature by name.
    pub signatures: BTreeMap<String, Signature>,
}

impl Library {
    /// The signature of this name.
    pub fn get(&self, name: &str) -> Option<&Signature> {
        self.signatures.get(name)
    }
    /// Adds or replaces a signature.
    pub fn insert(&mut self, name: impl Into<String>, s: Signature) {
        self.signatures.insert(name.into(), s);
    }

    /// Designed signatures for following a person, from human-robot following studies
    /// (preferred distances about 1.2–2.0 m, behind the person):
    /// `follow-distance`, `follow-behind`, `personal-space` (others' proxemic zones, the
    /// target's own excluded) and `target-visible` (8 m range).
    pub fn following() -> Self {
        let mut l = Self::default();
        l.insert("follow-distance", Signature::DistanceBand(DistanceBand { min: 1.2, max: 2.0, soft: 0.6 }));
        l.insert(
            "follow-behind",
            Signature::BearingSector(BearingSector {
                centre: std::f64::consts::PI,
                half_width: 0.6,
                soft: 1.2,
                use_motion: true,
            }),
        );
        l.insert(
            "personal-space",
            Signature::PersonalSpace(PersonalSpace { exclude_target: true, ..Default::default() }),
        );
        l.insert("target-visible", Signature::Visibility(Visibility { max_range: 8.0, soft: 1.0 }));
        l
    }
}
