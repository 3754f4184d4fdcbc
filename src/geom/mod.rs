//! Geometry: points, planes, polygons and the exact predicates.
mod expansion;
