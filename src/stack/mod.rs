//! The priority stack and its lexicographic solver.
