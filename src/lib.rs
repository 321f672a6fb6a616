#![doc = include_str!("../README.md")]
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(missing_docs)]

#[doc = include_str!("plant.md")]
pub use vsc_derive::plant;
pub use vsc_runtime::*;

/// `docs/TUTORIAL.md`, whose code blocks `cargo test --doc` compiles and runs.
#[cfg(doctest)]
#[doc = include_str!("../docs/TUTORIAL.md")]
pub struct Tutorial;
