//! The solver's integration tests in one crate (one test binary: each file linked on its own
//! made the release test build relink and re-instantiate the solver's generic code dozens of
//! times). Each module is one topic; `support` holds shared set-ups.

mod coupling_cycle;
mod coupling_me_body_force;
mod coupling_momentum_exchange;
mod coupling_psm;
mod coupling_psm_many;
mod coupling_rotation;
mod dem_buoyancy;
mod dem_conservation;
mod dem_errors;
mod dem_floor_reaction;
mod dem_many_particles;
mod dem_obstacles;
mod dem_periodic;
mod dem_restitution;
mod dem_rolling;
mod dem_subcycling;
mod dem_virtual_mass;
mod fluid_kbc;
mod fluid_operators;
mod fluid_zero_centred;
mod hostile_scenes;
mod long_runs;
mod lubrication;
mod particles_body_force;
mod particles_outlet;
mod safe_api;
mod scene_fuzz;
mod scene_initial_fields;
mod scene_memory;
mod scene_proptest;
mod scene_refusals;
mod scene_time_profiles;
mod scene_validation;
mod support;
