//! The harness's integration tests in one crate (one test binary, see the solver's
//! `tests/integration`). Each module is one topic.

mod analytical;
mod bench_compare;
mod bench_discs;
mod checkpoint;
mod cli;
mod cli_check;
mod cli_sequencing;
mod cylinder;
mod fem_references;
mod light_discs;
mod particles;
mod report_writer;
mod scene_reproduction;
mod sedimentation_bed;
mod sources;
mod study_quick;
mod vtk_series;
