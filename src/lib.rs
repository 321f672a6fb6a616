#![doc = include_str!("../README.md")]
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

pub use vsc_derive::plant;
pub use vsc_runtime::*;
