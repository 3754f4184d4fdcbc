//! Sphere sections.
