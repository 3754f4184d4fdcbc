//! 2D power diagrams by clipping (test oracle for plane sections).
