//! The lbdem harness: canonical cases, their references and checks, and the reports.

pub mod bench;
pub mod cases;
pub mod checkpoint;
pub mod commands;
pub mod fem;
pub mod provenance;
pub mod published;
pub mod report;
pub mod results;
pub mod study;
pub mod vtk;
