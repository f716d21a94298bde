//! The paper's learning and its evaluation on demonstrations collected from the simulated Pepper
//! (the scripted demonstrator, the rendered camera and the detector: (Cx, Cy) are detected, not
//! taken from ground truth), as [`views`] of demonstrations handed in by a collection (the
//! simulator's is the command line's, so this crate never sees the simulated world) or read from a
//! demonstrations recording ([`demos`]).
//!
//! A model folder ([`folder`]) holds the arm selector (`svm.json`), the two arms' generators
//! (`gru_*`), the demonstrations with their splits (`dataset.json`) and, for the paper's
//! comparisons, the same networks trained on the un-augmented data (`original/`),
//! sequence-to-sequence (`seq2seq/`) and without the held-out table positions
//! (`heldout_positions/`). [`train`] writes one, training its networks several at once
//! ([`networks`]); [`eval`] measures it into [`metrics`], [`by_position`] groups the errors by
//! table position and [`report`] writes the figures and `report.md`. [`shadow`] compares a shadow
//! replay's outputs with the kept node's.
//!
//! Errors are one enum per operation, each naming the file or field; a cause is part of the
//! message and not also returned by `source()`, so the binary's `{err:#}` and a node's logged
//! `{err}` both show it once.
//!
//! Modules import downwards only: `views` and `folder` are shared by collection and reading,
//! `measure` and `metrics` by the evaluation and what shows it.

pub mod by_position;
pub mod demos;
pub mod eval;
pub mod folder;
pub mod measure;
pub mod metrics;
pub mod networks;
mod plots;
pub mod progress;
pub mod report;
pub mod shadow;
pub mod train;
mod training_figure;
pub mod views;
