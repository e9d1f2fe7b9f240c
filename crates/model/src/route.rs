//! Routes on the ground plane (being written).
