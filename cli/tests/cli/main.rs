//! The `continuumnize` binary end to end, as one test binary: `simulate` (outputs, errors,
//! exit statuses), `fft` on synthetic and simulated strips, and the stone-wall damping study.

mod args;
mod big;
mod cells;
mod commands;
mod fft;
mod simulate;
mod stone_wall;
