//! Correlation functions of point sets (not yet implemented: see the open issues).
