//! Cross-crate validation of granlift: one integration binary (links once, runs fast).
//!
//! Each module states the invariant it checks in its own `//!`. Long runs are `#[ignore]`d;
//! run them with `cargo test --release --test integration -- --ignored`.

mod api_props;
mod contact_collision;
mod contact_hertz;
mod contact_history;
mod docs;
mod engine_ballistic;
mod engine_checkpoint;
mod engine_checkpoint_v5;
mod engine_conservation;
mod engine_contacts;
mod engine_golden;
mod engine_golden_matrix;
mod engine_ideal_stream;
mod engine_layers;
mod engine_neighbors;
mod engine_observers;
mod engine_placement;
mod engine_polygon;
mod engine_rectangle;
mod engine_reflect;
mod engine_restitution;
mod engine_single_impact;
mod engine_symmetry;
mod engine_threads;
mod geom_polygon;
mod geom_props;
mod reference;
mod theory_paper_form;
