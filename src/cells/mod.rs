//! Voronoi cells: domains, clipping, the parallel builder and validation.
