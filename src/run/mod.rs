//! The resistance run: the ship sails at a prescribed speed from open water through the ice
//! field (the paper's free-running set-up); the ice resistance is the time average of the
//! longitudinal ship-ice contact force once the whole ship is in the ice.

pub mod cfd_samples;
pub mod channel;
pub mod checkpoint;
pub mod coupled;
pub mod ensemble;
mod floe_water;
mod precision;
pub mod prepared;
pub mod recordings;
pub mod speed;
pub mod speed_record;
pub mod world;
