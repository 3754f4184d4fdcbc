//! The paper's experiments as functions of a configuration; `vorocosm reproduce`.
