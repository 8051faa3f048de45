//! The normalised cost map, following costmap_2d.
//!
//! costmap_2d costs are bytes: 254 lethal (an obstacle), 253 inscribed (the robot's inscribed
//! circle touches an obstacle), and beyond the inscribed radius
//! 252·exp(−k·(d − r_inscribed)) out to the inflation radius. stam keeps the same curve divided
//! by 254, so costs are in [0, 1]: [`LETHAL`] = 1, [`INSCRIBED`] = 253/254.
//!
//! Inflation needs each area's distance to the nearest obstacle, which a grid gives by an exact
//! distance transform ([`Space::obstacle_distance`]); graphs and rooms take their areas' static
//! costs. The result is max(static cost, inflation cost).

use crate::error::ParamError;
use crate::map::AreaMap;
use crate::space::{INSCRIBED, LETHAL, Space};
use serde::{Deserialize, Serialize};

/// Inflation parameters, as costmap_2d's inflation layer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflation {
    /// Radius of the robot's inscribed circle, metres (from the footprint).
    pub inscribed_radius: f64,
    /// Distance from obstacles beyond which cost is 0, metres.
    pub inflation_radius: f64,
    /// Exponential decay rate k, 1/m (costmap_2d `cost_scaling_factor`, default 10).
    pub cost_scaling_factor: f64,
}

impl Inflation {
    /// Checked parameters.
    pub fn new(
        inscribed_radius: f64,
        inflation_radius: f64,
        cost_scaling_factor: f64,
    ) -> Result<Self, ParamError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        let check = |what, ok, expected, value| ParamError::check("inflation", what, ok, expected, value);
        check("inscribed_radius", ok(inscribed_radius), "finite and ≥ 0", inscribed_radius)?;
        check(
            "inflation_radius",
            ok(inflation_radius) && inflation_radius >= inscribed_radius,
            "finite and ≥ inscribed_radius",
            inflation_radius,
        )?;
        check("cost_scaling_factor", ok(cost_scaling_factor), "finite and ≥ 0", cost_scaling_factor)?;
        Ok(Self { inscribed_radius, inflation_radius, cost_scaling_factor })
    }

    /// No inflation: only obstacles cost.
    pub fn none() -> Self {
        Self { inscribed_radius: 0.0, inflation_radius: 0.0, cost_scaling_factor: 0.0 }
    }

    /// Normalised cost at distance `d` metres from the nearest obstacle.
    pub fn cost_at(&self, d: f64) -> f32 {
        if d <= 0.0 {
            LETHAL
        } else if d <= self.inscribed_radius {
            INSCRIBED
        } else if d <= self.inflation_radius {
            let f = (-self.cost_scaling_factor * (d - self.inscribed_radius)).exp();
            ((252.0 / 254.0) * f) as f32
        } else {
            0.0
        }
    }
}

/// The normalised cost of every area: static cost, inflated where the space knows obstacle
/// distances.
pub fn costmap(space: &dyn Space, inflation: &Inflation) -> AreaMap {
    use rayon::prelude::*;
    if let Some(grid) = space.as_grid() {
        return grid_costmap(grid, inflation);
    }
    let n = space.len();
    let mut cost: Vec<f32> = (0..n).into_par_iter().map(|a| space.static_cost(a)).collect();
    if inflation.inflation_radius > 0.0
        && let Some(dist) = space.obstacle_distance()
    {
        cost.par_iter_mut().zip(dist.par_iter()).for_each(|(c, &d)| *c = c.max(inflation.cost_at(d)));
    }
    AreaMap::from_vec(cost)
}

/// [`costmap`] on a grid in one parallel pass over the squared distance transform: the same
/// arithmetic as through [`Space::obstacle_distance`] (√d² · resolution), without its copy.
fn grid_costmap(grid: &crate::space::GridSpace, inflation: &Inflation) -> AreaMap {
    use rayon::prelude::*;
    const CHUNK: usize = 1 << 14;
    let n = grid.len();
    let mut cost = vec![0.0f32; n];
    let d2 =
        if inflation.inflation_radius > 0.0 { Some(grid.squared_distance_transform_u32()) } else { None };
    let res = grid.resolution();
    cost.par_chunks_mut(CHUNK).enumerate().for_each(|(k, chunk)| {
        for (i, c) in chunk.iter_mut().enumerate() {
            let a = k * CHUNK + i;
            let base = grid.static_cost(a);
            *c = match &d2 {
                // NONE (no obstacle) is ∞ in the f64 transform: no inflation.
                Some(d2) if d2[a] == crate::space::edt::NONE => base,
                Some(d2) => base.max(inflation.cost_at((d2[a] as f64).sqrt() * res)),
                None => base,
            };
        }
    });
    AreaMap::from_vec(cost)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point2;
    use crate::space::{GridSpace, Space, is_lethal};

    #[test]
    fn costmap_2d_curve() {
        let inf = Inflation::new(0.2, 1.0, 10.0).unwrap();
        assert_eq!(inf.cost_at(0.0), 1.0);
        assert_eq!(inf.cost_at(0.1), INSCRIBED);
        // 252·exp(−10·0.1) / 254 at 0.3 m; costmap_2d's byte there is 92.
        let c = inf.cost_at(0.3);
        assert!((c - (252.0 / 254.0) * (-1.0f32).exp()).abs() < 1e-6);
        assert_eq!((c * 254.0) as u8, 92);
        assert_eq!(inf.cost_at(1.5), 0.0);
        assert!(Inflation::new(0.5, 0.2, 1.0).is_err());
        assert!(Inflation::new(f64::NAN, 1.0, 1.0).is_err());
    }

    /// The grid's one-pass costs are those of the general path (the trait's distances).
    #[test]
    fn grid_fast_path_equals_the_general_one() {
        let g = GridSpace::from_ascii(
            &["....#.....", "..........", "##....?...", ".......#.."],
            0.1,
            Point2::default(),
            ".",
            "?",
        )
        .unwrap();
        let inf = Inflation::new(0.12, 0.35, 6.0).unwrap();
        let dist = g.obstacle_distance().unwrap();
        let general: Vec<f32> = (0..g.len()).map(|a| g.static_cost(a).max(inf.cost_at(dist[a]))).collect();
        assert_eq!(&costmap(&g, &inf)[..], &general[..]);
        // No obstacle at all: nothing is inflated.
        let open = GridSpace::from_ascii(&["....", "...."], 0.1, Point2::default(), ".", "").unwrap();
        assert!(costmap(&open, &inf).iter().all(|&c| c == 0.0));
    }

    #[test]
    fn grid_is_inflated_around_walls() {
        let g = GridSpace::from_ascii(&["......#......"], 0.1, Point2::default(), ".", "").unwrap();
        let c = costmap(&g, &Inflation::new(0.15, 0.4, 5.0).unwrap());
        assert_eq!(c[6], LETHAL);
        assert!(is_lethal(c[5]) && is_lethal(c[7]), "0.1 m from the wall is inscribed");
        assert!(!is_lethal(c[4]) && c[4] > 0.0 && c[4] > c[3]);
        assert_eq!(c[0], 0.0);
    }
}
