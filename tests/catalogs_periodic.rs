//! A fixed-total catalog in a periodic box keeps every galaxy: faces that cross the box's faces
//! are sampled (their galaxies wrapped into the period), not dropped by the survey's filter.

use vorocosm::catalogs::catalog::{collect_catalog, CatalogParams};
use vorocosm::catalogs::sample::{Amount, SampleParams, Structure};
use vorocosm::catalogs::sky::SkyCosmology;
use vorocosm::catalogs::survey::{Survey, SurveyKind};
use vorocosm::cells::{Domain, Tessellation};
use vorocosm::seeds::SeedSet;

fn catalog(periodic: bool, on: Structure, n: u64) -> (usize, u64) {
    let side = 100.0;
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::cube(side)
    };
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 2).unwrap(), d).unwrap();
    let cosmology = SkyCosmology::euclidean(1.0).unwrap();
    let survey = Survey::preset(
        SurveyKind::Box,
        [side / 2.0; 3],
        d.bounds,
        None,
        0.0,
        &cosmology,
    )
    .unwrap();
    let cp = CatalogParams {
        sample: SampleParams {
            on,
            amount: Amount::Total(n),
            seed: 7,
            ..SampleParams::default()
        },
        survey,
        cosmology,
        photometry: None,
        radio: None,
    };
    let (rows, stats) = collect_catalog(&t, &cp, None, None).unwrap();
    for r in &rows {
        assert!(
            (0..3).all(|k| r.pos[k] >= 0.0 && r.pos[k] <= side),
            "{:?}",
            r.pos
        );
    }
    (rows.len(), stats.sample.galaxies)
}

#[test]
fn fixed_total_is_exact_in_periodic_and_walled_boxes() {
    for on in [Structure::Faces, Structure::Edges, Structure::Vertices] {
        for periodic in [false, true] {
            let (rows, drawn) = catalog(periodic, on, 20_000);
            assert_eq!(drawn, 20_000, "{on:?} periodic={periodic}: drawn");
            assert_eq!(rows, 20_000, "{on:?} periodic={periodic}: rows");
        }
    }
}
