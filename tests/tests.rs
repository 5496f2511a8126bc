//! Cross-crate validation of granlift: one integration binary (links once, runs fast).
//!
//! Each module states the invariant it checks in its own `//!`.

mod contact_collision;
mod geom_props;
mod theory_paper_form;
