//! One module per subcommand.

pub mod theory;
