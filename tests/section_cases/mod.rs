//! Tessellations and plane sets shared by the plane-section tests (`mod section_cases;`).

use vorocosm::prelude::*;
use vorocosm::sections::plane::{analysis_box, random_triples};
use vorocosm::sections::Plane;

/// Walls and periodic (1,000 Poisson seeds from `seed`), an amplify guard (800 from `seed + 1`),
/// lattice seeds in the identity frame (exact ties: finished cells among dual-form ones), and an
/// exact FCC lattice in its integer frame, periodic (every cell finished).
pub fn tessellations(seed: u64) -> Vec<(&'static str, Tessellation)> {
    let mut v = Vec::new();
    let walls = Domain::walls([0.0; 3], [6.0; 3]);
    let per = Domain::periodic([0.0; 3], [6.0; 3]);
    for (name, d) in [("walls", walls), ("periodic", per)] {
        let s = SeedSet::poisson(1000, &d.bounds, seed).unwrap();
        v.push((name, Tessellation::new(s, d).unwrap()));
    }
    let g = Domain::walls([0.0; 3], [5.0; 3])
        .with_amplify(vorocosm::cells::Amplify::volume(1.2))
        .unwrap();
    let s = SeedSet::poisson(800, &g.bounds, seed + 1).unwrap();
    v.push(("amplify", Tessellation::new(s, g).unwrap()));
    let d = Domain::walls([0.0; 3], [4.0; 3]);
    let s = SeedSet::lattice(Lattice::Bcc, 5, &d.bounds).unwrap();
    v.push(("bcc seeds", Tessellation::new(s, d).unwrap()));
    v.push((
        "fcc periodic",
        Tessellation::lattice(Lattice::Fcc, 5, Domain::periodic([0.0; 3], [3.0; 3])).unwrap(),
    ));
    v
}

/// The plane sets of `t`'s box: an axis plane alone (with `axis_alone`; through lattice faces
/// and vertices), an oblique plane, four planes, 41 random triples from `triples_seed` (123
/// planes).
pub fn plane_sets(t: &Tessellation, axis_alone: bool, triples_seed: u64) -> Vec<Vec<Plane>> {
    let b = t.domain().bounds;
    let at = |k: usize, f: f64| b.lo[k] + f * (b.hi[k] - b.lo[k]);
    let n = [0.3, -0.5, 0.8];
    let c: [f64; 3] = std::array::from_fn(|k| at(k, 0.45));
    let oblique = Plane::new(n, n[0] * c[0] + n[1] * c[1] + n[2] * c[2]).unwrap();
    let axis = Plane::axis(2, at(2, 0.5)).unwrap();
    let mut sets = Vec::new();
    if axis_alone {
        sets.push(vec![axis]);
    }
    sets.push(vec![oblique]);
    sets.push(vec![
        axis,
        Plane::axis(0, at(0, 0.25)).unwrap(),
        oblique,
        Plane::new([-0.6, 0.2, 0.7], 0.1 * c[0] + 0.7 * c[2]).unwrap(),
    ]);
    sets.push(random_triples(41, &analysis_box(t), triples_seed).unwrap());
    sets
}
