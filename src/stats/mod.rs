//! Statistics: histograms, the paper's χ², Kolmogorov–Smirnov, moments, parameter fits.
