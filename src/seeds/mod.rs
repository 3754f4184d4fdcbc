//! Seeds: generators, CSV input and the neighbour-search grid.
