//! Mock galaxy catalogs sampled on Voronoi faces (not yet implemented: see the open issues).
