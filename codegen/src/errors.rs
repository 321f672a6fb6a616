//! One collector for every error of a stage, each at its span (cxx's `Errors`, serde's
//! `Ctxt`): stages push what they find and stop at the end, so a declaration with
//! three mistakes gets three errors, not one.

use proc_macro2::TokenStream;
use syn::Error;

/// The errors found so far.
#[derive(Default)]
pub(crate) struct Errors(Option<Error>);

impl Errors {
    /// Adds `error`.
    pub(crate) fn push(&mut self, error: Error) {
        match &mut self.0 {
            Some(first) => first.combine(error),
            None => self.0 = Some(error),
        }
    }

    /// Adds `message` at the span of `origin`.
    pub(crate) fn at(&mut self, origin: &TokenStream, message: String) {
        self.push(Error::new_spanned(origin, message));
    }

    /// `Ok` if nothing was found, otherwise every error, combined.
    pub(crate) fn finish(self) -> syn::Result<()> {
        self.0.map_or(Ok(()), Err)
    }
}
