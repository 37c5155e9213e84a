//! Kinematics: chains, the mobile base and the whole-body model.
