//! The paper's pixel-lattice method (not yet implemented: see the open issues).
