//! Eigen-solver (in progress).
