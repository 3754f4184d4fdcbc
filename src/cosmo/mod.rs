//! Cosmology and photometry: magnitudes, fluxes, luminosity functions, N(z), Malmquist bias.
