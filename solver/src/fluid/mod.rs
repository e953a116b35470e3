//! The D2Q9 fluid: layout of the populations, collision operators, Guo forcing, the fused
//! stream–collide kernel, boundary links and obstacle masks.

pub mod band_rows;
pub mod bgk;
pub mod boundary;
pub mod collision;
pub mod curved;
pub mod domain;
mod even_odd;
pub mod forcing;
pub mod half_storage;
pub mod kbc;
pub mod lanes;
pub mod layout;
pub mod link_plan;
mod link_rows;
pub mod momentum_exchange;
pub mod obstacle;
pub mod pages;
pub mod probe;
pub mod stream_collide;

pub use band_rows::BandRows;
pub use boundary::{SideCondition, Sides, VelocityProfile};
pub use collision::{
    default_magic, Bgk, Collide, CollisionOperator, Mrt, Trt, DEFAULT_MAGIC, MRT_ODD_RATIO, TRT_ODD_RATIO,
};
pub use domain::{Divergence, Fluid};
pub use kbc::Kbc;
pub use layout::Layout;
pub use obstacle::Shape;
