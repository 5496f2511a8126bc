//! One module per subcommand.

pub mod collide;
pub mod run;
pub mod theory;
