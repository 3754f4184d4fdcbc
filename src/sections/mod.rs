//! Sections of the tessellation by planes, wedges and spheres.
