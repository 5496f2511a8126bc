//! One module per subcommand.

pub mod bench;
pub mod collide;
pub mod lammps_data;
pub mod plot;
pub mod reproduce;
pub mod run;
pub mod sweep;
pub mod theory;
